#pragma once
//! A small pool of std::threads for the phases of one step (docs/PERFORMANCE.md, "Threads"): the
//! caller runs tasks too. Between calls a worker spins on an atomic for a bounded time
//! (kSpinSeconds), then sleeps on a condition variable, so an idle pool does not busy-wait.
//! Measured on the 2-core machine (paper riser, 2 threads): a sleeping worker took 30-70 us to
//! wake for a call; with a 100 us spin it slept through the gas solve every step, started the
//! move 63 us late and ran its half slower; with 1 ms (longer than the paper grid's gas solve,
//! 0.4 ms) it starts within 2 us. wake() starts the wake-up at the top of a step for grids
//! whose gas solve is longer. Tasks go to threads in fixed blocks (run()): with tasks handed
//! out first come, first served, the threads swapped halves of the particles from phase to
//! phase, and the threaded move ran at 1.2x instead of 1.8x. Results never depend on the thread
//! count: the callers partition work so that every floating-point sum keeps the serial order
//! (each cell's sums by one task) and only exact integer counts are combined across tasks.
#include <atomic>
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
  //! How long a worker spins for the next call before it sleeps: longer than the serial parts
  //! between two threaded phases, the gas solve of the paper grid included.
  static constexpr double kSpinSeconds = 1e-3;
  //! threads >= 1: threads - 1 workers beside the calling thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int size() const { return static_cast<int>(workers_.size()) + 1; }
  //! Runs fn(task, thread) for every task in [0, tasks) and returns when all are done; `thread`
  //! in [0, size()) identifies the executing thread (for per-thread scratch). Thread t owns the
  //! t-th contiguous block of tasks and runs it first, in order, then takes what is left of the
  //! others' blocks: with the same blocks from phase to phase a thread mostly touches the
  //! particles it touched last (they are in its own cache), while a late or slow thread is still
  //! covered. Which thread runs a task never changes a result. If tasks throw, the exception of the lowest task index is rethrown
  //! after every task has finished (so the error a run reports is the serial one's). Not
  //! reentrant: one caller at a time, and fn must not call run.
  void run(int tasks, const std::function<void(int task, int thread)>& fn);
  //! A call is coming soon: sleeping workers wake and spin for it (a hint; never required).
  void wake();

 private:
  void work(int thread);
  void drain(int thread);
  std::vector<std::thread> workers_;
  // The call: published by the release store of generation_, read after its acquire load.
  const std::function<void(int, int)>* fn_ = nullptr;
  // Per thread: the next unclaimed task of its block (one cache line each: no false sharing).
  struct alignas(64) Block {
    std::atomic<int> next{0};
    int end = 0;
  };
  std::vector<Block> blocks_;
  std::atomic<int> checkedOut_{0};  // workers done with the current call (each takes part in every call)
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> alert_{0};  // bumped by wake()
  std::atomic<int> sleepers_{0};  // workers waiting on wake_ (the caller notifies only then)
  std::mutex mutex_;              // guards the sleep and the error record
  std::condition_variable wake_;
  int errorTask_ = -1;
  std::exception_ptr error_;
};

}  // namespace riser
