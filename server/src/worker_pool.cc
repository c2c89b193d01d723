#include "src/worker_pool.h"

#include <exception>
#include <utility>

#include <spdlog/spdlog.h>

#include "src/metrics.h"

namespace gearrattle::server {

WorkerPool::WorkerPool(int threads, std::size_t queue_capacity, ServerMetrics* metrics)
    : queue_capacity_(queue_capacity), metrics_(metrics) {
  const int count = threads < 1 ? 1 : threads;
  threads_.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) threads_.emplace_back([this] { Run(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

bool WorkerPool::TrySubmit(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || queue_.size() >= queue_capacity_ + static_cast<std::size_t>(idle_)) {
      return false;
    }
    queue_.push_back(std::move(task));
    metrics_->JobQueued();
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::TrySubmitIfIdle(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || static_cast<std::size_t>(idle_) <= queue_.size()) return false;
    queue_.push_back(std::move(task));
    metrics_->JobQueued();
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::HasWaitingTasks() {
  std::lock_guard lock(mutex_);
  return queue_.size() > static_cast<std::size_t>(idle_);
}

void WorkerPool::Run() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      ++idle_;
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      --idle_;
      if (queue_.empty()) return;  // stopping, and nothing left to run
      task = std::move(queue_.front());
      queue_.pop_front();
      metrics_->JobStarted();
    }
    // Tasks report their own errors to their RPC; this only keeps the worker alive.
    try {
      task();
    } catch (const std::exception& e) {
      spdlog::error("worker task threw: {}", e.what());
    } catch (...) {
      spdlog::error("worker task threw a non-standard exception");
    }
    metrics_->JobFinished();
  }
}

}  // namespace gearrattle::server
