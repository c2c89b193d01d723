#include "sharded_sweep.h"

#include <chrono>
#include <exception>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_set>
#include <utility>
#include <vector>

#include "rpc_errors.h"
#include "sweep_shards.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

constexpr auto kFirstRetryDelay = std::chrono::milliseconds(200);

// UNKNOWN is never sent by the server: gRPC reports it for a stream that ended without
// a status, which is what a proxy in front of the replicas (the HAProxy of
// docker/compose.yaml) passes on when the replica streaming a shard dies.
bool IsTransient(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::RESOURCE_EXHAUSTED ||
         code == grpc::StatusCode::ABORTED || code == grpc::StatusCode::CANCELLED ||
         code == grpc::StatusCode::UNKNOWN;
}

class ShardedSweep {
 public:
  ShardedSweep(v1::GearRattle::Stub& stub, const GlobalOptions& global,
               const v1::SweepRequest& request, const SweepPointSink& sink)
      : stub_(stub), request_(request), sink_(sink), total_(GridSize(request)) {
    // One deadline for the whole sweep, whatever the number of calls and retries.
    grpc::ClientContext probe;
    ApplyDeadline(global, std::nullopt, &probe);
    if (global.timeout_s) deadline_ = probe.deadline();
  }

  grpc::Status Run(int shards) {
    std::vector<std::thread> threads;
    for (v1::SweepRequest& shard : SplitSweep(request_, shards)) {
      threads.emplace_back([this, shard = std::move(shard)] { RunShard(shard); });
    }
    for (std::thread& thread : threads) thread.join();
    if (sink_error_) std::rethrow_exception(sink_error_);
    return status_;
  }

 private:
  // The shard and whatever it leaves undone, until done, out of retries or stopped.
  void RunShard(v1::SweepRequest shard) {
    for (int retries = 0; !Stopped(); ++retries) {
      const grpc::Status status = RunCall(shard);
      if (status.ok() || Stopped()) return;
      if (!IsTransient(status.error_code()) || retries >= kShardRetries) {
        Fail(status);
        return;
      }
      const auto delay = kFirstRetryDelay * (1 << retries);
      {
        std::lock_guard lock(mutex_);  // also keeps the shards' warnings apart on stderr
        shard = RemainingShard(shard, delivered_);
        const std::uint64_t points = SelectedPoints(shard);
        if (shard.points().empty()) return;  // it failed after its last point: nothing to redo
        std::cerr << "warning: a sweep shard failed (" << StatusCodeName(status.error_code())
                  << ": " << status.error_message() << "); retrying its " << points
                  << " remaining point(s) in " << delay.count() << " ms (retry " << retries + 1
                  << " of " << kShardRetries << ")\n";
      }
      std::this_thread::sleep_for(delay);
    }
  }

  grpc::Status RunCall(const v1::SweepRequest& shard) {
    grpc::ClientContext context;
    if (deadline_) context.set_deadline(*deadline_);
    {
      std::lock_guard lock(mutex_);
      if (stopped_) return grpc::Status::CANCELLED;
      contexts_.push_back(&context);
    }
    auto reader = stub_.Sweep(&context, shard);
    v1::SweepPoint point;
    while (reader->Read(&point)) {
      point.set_total(total_);  // the shard's count is its own; the sweep's is wanted
      Deliver(point);
    }
    const grpc::Status status = reader->Finish();
    std::lock_guard lock(mutex_);
    std::erase(contexts_, &context);
    return status;
  }

  // A point is delivered once: a line retried whole under continuation sends again the
  // points it had already delivered (with the same values, now from the cache).
  void Deliver(const v1::SweepPoint& point) {
    std::lock_guard lock(mutex_);
    if (stopped_ || !delivered_.insert(point.index()).second) return;
    try {
      sink_(point);
    } catch (...) {
      sink_error_ = std::current_exception();
      StopLocked();
    }
  }

  void Fail(const grpc::Status& status) {
    std::lock_guard lock(mutex_);
    if (status_.ok()) status_ = status;
    StopLocked();
  }

  // Nobody needs the other shards' points any more: stop the servers computing them.
  void StopLocked() {
    stopped_ = true;
    for (grpc::ClientContext* context : contexts_) context->TryCancel();
  }

  bool Stopped() {
    std::lock_guard lock(mutex_);
    return stopped_;
  }

  v1::GearRattle::Stub& stub_;
  const v1::SweepRequest& request_;
  const SweepPointSink& sink_;
  const std::uint64_t total_;
  std::optional<std::chrono::system_clock::time_point> deadline_;

  std::mutex mutex_;  // guards everything below, and calls of sink_
  std::unordered_set<std::uint64_t> delivered_;
  std::vector<grpc::ClientContext*> contexts_;
  bool stopped_ = false;
  grpc::Status status_;
  std::exception_ptr sink_error_;
};

}  // namespace

grpc::Status RunShardedSweep(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                             const v1::SweepRequest& request, int shards,
                             const SweepPointSink& sink) {
  return ShardedSweep(stub, global, request, sink).Run(shards);
}

}  // namespace gearrattle::cli
