#pragma once
//! A small pool of std::threads for the phases of one step (docs/PERFORMANCE.md, "Threads"): the
//! caller runs tasks too; workers sleep on a condition variable between calls (no busy-waiting
//! when idle). Results never depend on the thread count: the callers partition work so that
//! every floating-point sum keeps the serial order (each cell's sums by one task) and only exact
//! integer counts are combined across tasks.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace riser {

class ThreadPool {
 public:
  //! threads >= 1: threads - 1 workers beside the calling thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int size() const { return static_cast<int>(workers_.size()) + 1; }
  //! Runs fn(task, thread) for every task in [0, tasks) and returns when all are done; `thread`
  //! in [0, size()) identifies the executing thread (for per-thread scratch). Tasks go to
  //! threads in any order. If tasks throw, the exception of the lowest task index is rethrown
  //! after every task has finished (so the error a run reports is the serial one's).
  void run(int tasks, const std::function<void(int task, int thread)>& fn);

 private:
  void work(int thread);
  void drain(int thread);
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  int tasks_ = 0, next_ = 0, finished_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  int errorTask_ = -1;
  std::exception_ptr error_;
};

}  // namespace riser
