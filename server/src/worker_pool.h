// A bounded pool of threads of its own for solver work, so that no computation ever
// runs on a gRPC thread. At most `threads` tasks run and at most `queue_capacity` wait;
// beyond that TrySubmit refuses, and the caller answers RESOURCE_EXHAUSTED instead of
// letting memory and latency grow without bound. Queued and running tasks are the
// gauges gearrattle_jobs_queued and gearrattle_jobs_in_flight of the service's metrics.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gearrattle::server {

class ServerMetrics;

class WorkerPool {
 public:
  // `metrics` (not owned, not null) counts queued and running tasks.
  WorkerPool(int threads, std::size_t queue_capacity, ServerMetrics* metrics);
  // Runs every task already accepted, then joins: a task may be the only thing that
  // will ever finish its RPC, so none is dropped.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task`; false (and `task` dropped) when the queue is full or the pool stops.
  bool TrySubmit(std::function<void()> task);

  // Queues `task` only if a worker is idle right now with nothing queued ahead of it:
  // for optional extra parallelism (sweep helpers) that must neither wait in the queue
  // nor take queue room from other calls.
  bool TrySubmitIfIdle(std::function<void()> task);

  // True when some accepted task waits for a worker: borrowed capacity should be
  // given back.
  bool HasWaitingTasks();

  int threads() const { return static_cast<int>(threads_.size()); }
  std::size_t queue_capacity() const { return queue_capacity_; }

 private:
  void Run();

  const std::size_t queue_capacity_;
  ServerMetrics* const metrics_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  int idle_ = 0;  // workers waiting for a task
  bool stopping_ = false;
  std::vector<std::thread> threads_;  // last: started once the rest is initialized
};

}  // namespace gearrattle::server
