#include "core/util/ThreadPool.hpp"

#include <chrono>

namespace riser {

namespace {

// A plain reload, without PAUSE: under KVM, loops of PAUSE can trigger pause-loop exits that
// deschedule the spinning vCPU (the spin is short, so the power PAUSE would save is small).
inline void relax() { std::atomic_signal_fence(std::memory_order_seq_cst); }

}  // namespace

ThreadPool::ThreadPool(int threads) : blocks_(threads) {
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::drain(int thread) {
  // Take tasks until none is left; record the exception of the lowest failing task.
  // Own block first, then the others' in turn.
  const auto& fn = *fn_;
  const int n = static_cast<int>(blocks_.size());
  for (int k = 0; k < n; ++k) {
    Block& b = blocks_[(thread + k) % n];
    for (int task; (task = b.next.fetch_add(1, std::memory_order_relaxed)) < b.end;) {
      try {
        fn(task, thread);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (errorTask_ < 0 || task < errorTask_) errorTask_ = task, error_ = std::current_exception();
      }
    }
  }
}

void ThreadPool::work(int thread) {
  using Clock = std::chrono::steady_clock;
  const auto spin = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kSpinSeconds));
  std::uint64_t seen = 0, alerted = 0;
  for (;;) {
    // Spin for the next call (checking the clock every 256 rounds), then sleep.
    const auto until = Clock::now() + spin;
    bool called = false;
    for (unsigned round = 1;; ++round) {
      if (stop_.load(std::memory_order_acquire)) return;
      if (generation_.load(std::memory_order_acquire) != seen) {
        called = true;
        break;
      }
      relax();
      if (round % 256 == 0 && Clock::now() > until) break;
    }
    if (!called) {
      std::unique_lock<std::mutex> lock(mutex_);
      alerted = alert_.load();
      sleepers_.fetch_add(1);  // seq_cst, paired with run(): either run sees a sleeper, or we see its generation
      wake_.wait(lock, [&] { return stop_.load() || generation_.load() != seen || alert_.load() != alerted; });
      sleepers_.fetch_sub(1);
      if (stop_.load()) return;
      if (generation_.load() == seen) continue;  // woken by wake(): spin for the call
    }
    seen = generation_.load(std::memory_order_acquire);
    drain(thread);
    checkedOut_.fetch_add(1, std::memory_order_release);  // releases the tasks' writes to the caller
  }
}

void ThreadPool::wake() {
  alert_.fetch_add(1);  // seq_cst, as the generation in run()
  if (sleepers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    wake_.notify_all();
  }
}

void ThreadPool::run(int tasks, const std::function<void(int, int)>& fn) {
  if (tasks <= 0) return;
  if (workers_.empty()) {  // one thread: in order, the first exception stops it (as a plain loop)
    for (int t = 0; t < tasks; ++t) fn(t, 0);
    return;
  }
  // Every worker takes part in every call and checks out when it finds no task left; the call
  // returns only after all have, so no worker still reads this call's state when the next one
  // writes it.
  fn_ = &fn;
  const int n = static_cast<int>(blocks_.size());
  for (int t = 0; t < n; ++t) {
    blocks_[t].next.store(static_cast<int>(static_cast<long long>(tasks) * t / n), std::memory_order_relaxed);
    blocks_[t].end = static_cast<int>(static_cast<long long>(tasks) * (t + 1) / n);
  }
  errorTask_ = -1;
  error_ = nullptr;
  checkedOut_.store(0, std::memory_order_relaxed);
  generation_.fetch_add(1);  // seq_cst: publishes the call
  if (sleepers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }  // a worker between its check and its wait holds it
    wake_.notify_all();
  }
  drain(0);
  const int workers = static_cast<int>(workers_.size());
  while (checkedOut_.load(std::memory_order_acquire) < workers) relax();
  std::exception_ptr e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = error_;
  }
  if (e) std::rethrow_exception(e);
}

}  // namespace riser
