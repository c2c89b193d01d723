#include "sharded_sweep.h"

#include <chrono>
#include <deque>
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
      : stub_(stub), request_(request), sink_(sink) {
    // One deadline for the whole sweep, whatever the number of calls and retries.
    grpc::ClientContext probe;
    ApplyDeadline(global, std::nullopt, &probe);
    if (global.timeout_s) deadline_ = probe.deadline();
  }

  grpc::Status Run(int shards) {
    std::vector<std::thread> threads;
    for (SweepShard& shard : SplitSweep(request_, shards)) {
      threads.emplace_back([this, shard = std::move(shard)] { RunShard(shard); });
    }
    for (std::thread& thread : threads) thread.join();
    RunRejectedShards();
    if (sink_error_) std::rethrow_exception(sink_error_);
    return status_;
  }

 private:
  // The shard and whatever it leaves undone, until done, out of retries or stopped.
  void RunShard(const SweepShard& first) {
    std::deque<SweepShard> todo = {first};
    int retries = 0;
    while (!todo.empty() && !Stopped()) {
      const SweepShard shard = std::move(todo.front());
      todo.pop_front();
      const grpc::Status status = RunCall(shard);
      if (status.ok() || Stopped()) continue;
      if (status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
        Defer(shard, status);
        continue;
      }
      if (!IsTransient(status.error_code()) || retries >= kShardRetries) {
        Fail(status);
        return;
      }
      const auto delay = kFirstRetryDelay * (1 << retries);
      ++retries;
      std::vector<SweepShard> rest;
      {
        std::lock_guard lock(mutex_);  // also keeps the shards' warnings apart on stderr
        rest = RemainingShards(request_, shard, delivered_);
        std::size_t points = 0;
        for (const SweepShard& piece : rest) points += piece.inner.size() * piece.outer.size();
        if (points == 0) continue;  // it failed after its last point: nothing to redo
        std::cerr << "warning: a sweep shard failed (" << StatusCodeName(status.error_code())
                  << ": " << status.error_message() << "); retrying its " << points
                  << " remaining point(s) in " << delay.count() << " ms (retry " << retries
                  << " of " << kShardRetries << ")\n";
      }
      std::this_thread::sleep_for(delay);
      for (SweepShard& piece : rest) todo.push_back(std::move(piece));
    }
  }

  // A shard with no point that resolves is rejected whole (INVALID_ARGUMENT), while the
  // unsharded sweep would report those points one by one, as invalid. Such a shard waits
  // until the others are done; then, if any point of the sweep was valid, it runs again
  // with that point added, and its invalid points come out as in the unsharded sweep.
  // Without a valid point anywhere, the sweep fails as the unsharded one does.
  void Defer(const SweepShard& shard, const grpc::Status& status) {
    std::lock_guard lock(mutex_);
    if (rejected_status_.ok()) rejected_status_ = status;
    rejected_.push_back(shard);
  }

  // After every shard thread has ended: nothing else touches the members any more.
  void RunRejectedShards() {
    if (rejected_.empty() || Stopped()) return;
    if (!valid_point_) {
      Fail(rejected_status_);
      return;
    }
    std::vector<SweepShard> rejected = std::move(rejected_);
    rejected_.clear();
    for (const SweepShard& shard : rejected) {
      std::optional<SweepShard> widened =
          WithValidPoint(request_, shard, valid_point_->first, valid_point_->second);
      if (!widened) {
        Fail(rejected_status_);
        return;
      }
      RunShard(*widened);  // with its retries; rejected again, it lands in rejected_
    }
    if (!rejected_.empty()) Fail(rejected_status_);
  }

  grpc::Status RunCall(const SweepShard& shard) {
    grpc::ClientContext context;
    if (deadline_) context.set_deadline(*deadline_);
    {
      std::lock_guard lock(mutex_);
      if (stopped_) return grpc::Status::CANCELLED;
      contexts_.push_back(&context);
    }
    auto reader = stub_.Sweep(&context, shard.request);
    v1::SweepPoint point;
    while (reader->Read(&point)) {
      ToOriginalPoint(request_, shard, &point);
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
    if (!valid_point_ && point.valid()) {
      valid_point_ = {point.inner_index(), point.outer_index()};
    }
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
  std::optional<std::chrono::system_clock::time_point> deadline_;

  std::mutex mutex_;  // guards everything below, and calls of sink_
  std::unordered_set<std::uint64_t> delivered_;
  std::vector<grpc::ClientContext*> contexts_;
  bool stopped_ = false;
  grpc::Status status_;
  std::exception_ptr sink_error_;
  std::optional<std::pair<std::size_t, std::size_t>> valid_point_;  // (inner, outer) indices
  std::vector<SweepShard> rejected_;  // see Defer
  grpc::Status rejected_status_;
};

}  // namespace

grpc::Status RunShardedSweep(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                             const v1::SweepRequest& request, int shards,
                             const SweepPointSink& sink) {
  return ShardedSweep(stub, global, request, sink).Run(shards);
}

}  // namespace gearrattle::cli
