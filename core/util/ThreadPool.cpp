#include "core/util/ThreadPool.hpp"

namespace riser {

ThreadPool::ThreadPool(int threads) {
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::drain(int thread) {
  // Take tasks until none is left; record the exception of the lowest failing task.
  std::unique_lock<std::mutex> lock(mutex_);
  while (next_ < tasks_) {
    const int task = next_++;
    const auto* fn = fn_;
    lock.unlock();
    std::exception_ptr e;
    try {
      (*fn)(task, thread);
    } catch (...) {
      e = std::current_exception();
    }
    lock.lock();
    if (e && (errorTask_ < 0 || task < errorTask_)) errorTask_ = task, error_ = e;
    if (++finished_ == tasks_) done_.notify_all();
  }
}

void ThreadPool::work(int thread) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    drain(thread);
  }
}

void ThreadPool::run(int tasks, const std::function<void(int, int)>& fn) {
  if (tasks <= 0) return;
  if (workers_.empty()) {  // one thread: in order, the first exception stops it (as a plain loop)
    for (int t = 0; t < tasks; ++t) fn(t, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    tasks_ = tasks;
    next_ = 0;
    finished_ = 0;
    errorTask_ = -1;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  drain(0);
  std::exception_ptr e;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_ == tasks_; });
    e = error_;
    fn_ = nullptr;
    tasks_ = 0;
  }
  if (e) std::rethrow_exception(e);
}

}  // namespace riser
