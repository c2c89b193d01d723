// Sweep: steady states over a 1-D or 2-D grid, streamed point by point as they finish.
//
// Why not core::RunSweep: it solves every point itself, so it could neither consult the
// cache nor share single-flight computations with SteadyState calls. The server
// therefore iterates the grid with core's building blocks (ApplySweepValue,
// ResolveModel, SolveSteadyState) and the same rules as RunSweep, so the numbers are
// RunSweep's:
//  - without continuation every point is a work item of its own and starts from
//    model.initial_state;
//  - with continuation a whole inner line is one work item, walked forward or backward,
//    each point starting from the last Poincare point of its predecessor when that one
//    converged (else from model.initial_state). The start state is part of the cache
//    key, so a cached point is exactly the point continuation would compute.
// A point's value never depends on which thread ran it or when, so results are
// deterministic whatever the parallelism.
//
// Parallelism: the call takes one pool slot like any other and then borrows workers
// that are idle at that moment (WorkerPool::TrySubmitIfIdle), up to max_sweep_threads,
// re-checking after each work item. A borrowed worker goes back as soon as another
// call waits for one, after its current point; in the middle of a continuation line it
// hands the rest of the line (and the state to start it from) back to the call. A big
// sweep thus uses a quiet server fully but never queues ahead of, or holds workers
// away from, other calls.
//
// A slow or stalled client: only the call's own worker (the owner) ever waits for the
// client. Every point reserves room in the outgoing queue before it is computed, so a
// Write never blocks; the owner waits for room, a borrowed worker that finds none goes
// back (handing back the rest of its line). The owner stays until the borrowed workers
// are gone, since it must pick up whatever they hand back. So a client that stops
// reading holds one worker, the one its call was admitted with, until its deadline
// or cancellation (or keepalive noticing a dead peer) ends the call.
//
// Cache entries are shared with SteadyState: the same key and the same value (orbit
// included), so a point's cache_key can be passed on to SteadyState with the point's
// inputs. The cost is the orbit's storage for each point (about
// samples_per_period * 50 bytes); lower options.samples_per_period for very large grids.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cache/cache_key.h"
#include "gearrattle/sweep.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/request_log.h"
#include "src/status.h"
#include "src/steady_cache.h"
#include "src/stream_writer.h"

namespace gearrattle::server {
namespace {

// Points are small (a few kB with the envelopes); a few per helper keeps them flowing.
constexpr std::size_t kQueuedPoints = 16;

// How often a worker waiting for the owner's conditions (room in the stream, borrowed
// workers leaving) looks at the cancellation token, which nothing notifies it of.
constexpr auto kWaitPoll = std::chrono::milliseconds(10);

struct WorkItem {
  std::size_t outer_index;
  std::size_t inner_begin;
  std::size_t inner_end;  // exclusive
  // Where the item's first point starts: model.initial_state, or under continuation,
  // for the rest of a line handed back, what its predecessor left.
  core::State start;
};

class SweepCall final : public StreamWriter<v1::SweepPoint> {
 public:
  SweepCall(ServiceContext* service, const v1::SweepRequest& request)
      // One message more than points reserve room for (see TryReserveRoom): a slot goes
      // back in OnWriteDone just before StreamWriter pops its message.
      : StreamWriter(&service->tracker, kQueuedPoints + 1), service_(service), log_("Sweep") {
    if (!admitted()) {
      Complete(DrainingStatus());
      return;
    }
    try {
      Prepare(request);
    } catch (...) {
      Complete(ToGrpcStatus(std::current_exception()));
      return;
    }
    active_helpers_ = 1;
    if (!service_->pool.TrySubmit([this] { RunFirst(); })) {
      Complete(PoolFullStatus());
    }
  }

  // Each message written gives back the room its point reserved. First, since the base
  // class may finish the call, after which this object may be gone.
  void OnWriteDone(bool ok) override {
    ReleaseRoom();
    StreamWriter::OnWriteDone(ok);
  }

 private:
  void Prepare(const v1::SweepRequest& request) {
    base_ = FromProto(request.model());
    std::vector<core::FieldViolation> violations;
    auto collect = [&violations](auto&& convert) {
      try {
        convert();
      } catch (const core::InvalidInputError& error) {
        violations.insert(violations.end(), error.violations().begin(), error.violations().end());
      }
    };
    collect([&] { inner_ = ToSweepAxis(request.inner(), "inner", base_); });
    if (HasAxis(request.outer())) {
      collect([&] { outer_ = ToSweepAxis(request.outer(), "outer", base_); });
    }
    collect([&] { continuation_ = ToContinuation(request.continuation()); });
    if (violations.empty() && outer_ && outer_->parameter == inner_.parameter) {
      violations.push_back({"outer.parameter", request.outer().parameter(),
                            "a parameter other than inner.parameter"});
    }
    if (!violations.empty()) throw core::InvalidInputError(std::move(violations));

    options_ = ToSteadyStateOptions(request.options(), base_);
    // The options, initial state and solver are the same for every point: core's rules
    // for them apply here, before any point is keyed (the cache key encoder would
    // otherwise reject a non-finite value under its own field name).
    core::ViolationCollector option_violations;
    options_.CheckInto(&option_violations);
    option_violations.ThrowIfAny();
    // The points' answers carry no orbit, but it is computed and cached all the same
    // (see the top of this file); keep_orbit_samples is not part of the key.
    CheckSteadyLimits(options_, service_->limits);
    inner_count_ = inner_.values.size();
    outer_count_ = outer_ ? outer_->values.size() : 1;
    total_ = static_cast<std::uint64_t>(inner_count_) * outer_count_;
    CheckSweepLimits(total_, service_->limits);

    for (std::size_t o = 0; o < outer_count_; ++o) {
      if (continuation_ == core::ContinuationDirection::kNone) {
        for (std::size_t i = 0; i < inner_count_; ++i) {
          work_.push_back({o, i, i + 1, base_.initial_state});
        }
      } else {
        work_.push_back({o, 0, inner_count_, base_.initial_state});
      }
    }
    max_helpers_ = service_->max_sweep_threads > 0 ? service_->max_sweep_threads
                                                    : service_->pool.threads();
  }

  // The specs of point (o, i) and the renames that attribute swept fields to the axis
  // value that set them.
  void PointSpecs(std::size_t o, std::size_t i, core::GearPairSpec* gear_pair,
                  core::LoadingSpec* loading, std::vector<FieldRename>* renames) const {
    *gear_pair = base_.gear_pair;
    *loading = base_.loading;
    core::ApplySweepValue(inner_.parameter, inner_.values[i], gear_pair, loading);
    renames->push_back({CoreFieldOf(inner_.parameter), "inner.values[" + std::to_string(i) + "]"});
    if (outer_) {
      core::ApplySweepValue(outer_->parameter, outer_->values[o], gear_pair, loading);
      renames->push_back(
          {CoreFieldOf(outer_->parameter), "outer.values[" + std::to_string(o) + "]"});
    }
  }

  // A grid on which no point resolves is a bad request, not a stream of failures; the
  // first point's violations say why. Usually point 0 resolves and this costs nothing.
  std::optional<grpc::Status> RejectIfNoPointResolves() const {
    std::optional<grpc::Status> first_rejection;
    for (std::size_t index = 0; index < total_; ++index) {
      if (cancelled()) return std::nullopt;
      core::GearPairSpec gear_pair;
      core::LoadingSpec loading;
      std::vector<FieldRename> renames;
      PointSpecs(index / inner_count_, index % inner_count_, &gear_pair, &loading, &renames);
      try {
        core::ResolveModel(gear_pair, loading, base_.damping_law);
        return std::nullopt;
      } catch (...) {
        if (!first_rejection) first_rejection = ToGrpcStatus(std::current_exception(), renames);
      }
    }
    return first_rejection;
  }

  void RunFirst() {
    std::optional<grpc::Status> rejection;
    try {
      rejection = RejectIfNoPointResolves();
    } catch (...) {
      rejection = ToGrpcStatus(std::current_exception());
    }
    if (rejection) {
      Complete(std::move(*rejection));
      return;
    }
    RunHelper(/*borrowed=*/false);
  }

  // Each helper takes work items until none is left, then leaves; a borrowed one also
  // leaves when other calls wait for a worker or the stream has no room. The owner
  // stays while borrowed helpers run (they may hand work back) and is then the last
  // one out, unless the call failed or was cancelled. The last one out finishes the
  // call.
  void RunHelper(bool borrowed) {
    for (;;) {
      if (cancelled() || failed_.load()) break;
      if (borrowed && (service_->pool.HasWaitingTasks() || !HasRoom())) break;
      // Read before looking for work: only borrowed helpers hand work back, and they do
      // it before they leave, so once the owner is alone nothing more can come back.
      const bool alone = !borrowed && active_helpers_.load() == 1;
      std::optional<WorkItem> item = TakeItem();
      if (!item) {
        if (borrowed || alone) break;
        // Until work comes back or the borrowed helpers are gone. A helper notifies
        // before it leaves (see below), so the last one's departure is seen by the
        // poll: the end of a sweep may come up to kWaitPoll late.
        WaitForOwnerEvent([this] { return HasHandedBack() || active_helpers_.load() == 1; });
        continue;
      }
      Recruit();
      try {
        if (!RunItem(*item, borrowed)) break;
      } catch (...) {
        std::lock_guard lock(error_mutex_);
        if (!first_error_) first_error_ = std::current_exception();
        failed_ = true;
      }
    }
    // Before the count drops: once it has, the owner (or the last one out) may finish
    // the call and the object may be gone.
    if (borrowed) NotifyOwner();
    if (active_helpers_.fetch_sub(1) == 1) CompleteSweep();
  }

  // Work handed back comes first: it is the rest of a line someone started.
  std::optional<WorkItem> TakeItem() {
    {
      std::lock_guard lock(items_mutex_);
      if (!handed_back_.empty()) {
        const WorkItem item = handed_back_.back();
        handed_back_.pop_back();
        return item;
      }
    }
    const std::size_t index = next_item_.fetch_add(1);
    if (index >= work_.size()) return std::nullopt;
    return work_[index];
  }

  void HandBack(const WorkItem& item) {
    std::lock_guard lock(items_mutex_);
    handed_back_.push_back(item);
  }

  bool HasHandedBack() {
    std::lock_guard lock(items_mutex_);
    return !handed_back_.empty();
  }

  // Borrows one more idle worker while there is work nobody has taken and room in the
  // stream for it to write to.
  void Recruit() {
    if (next_item_.load() >= work_.size() || !HasRoom()) return;
    if (active_helpers_.fetch_add(1) >= max_helpers_ ||
        !service_->pool.TrySubmitIfIdle([this] { RunHelper(/*borrowed=*/true); })) {
      // The caller is a helper itself, so the count cannot reach zero here.
      active_helpers_.fetch_sub(1);
    }
  }

  // Room in the outgoing stream: room_used_ counts the messages queued for writing plus
  // the points being computed that reserved a place among them. At most kQueuedPoints,
  // one less than the StreamWriter's capacity, so that a Write holding a reservation
  // never waits for the client.
  bool HasRoom() const { return room_used_.load() < kQueuedPoints; }

  bool TryReserveRoom() {
    std::size_t used = room_used_.load();
    while (used < kQueuedPoints) {
      if (room_used_.compare_exchange_weak(used, used + 1)) return true;
    }
    return false;
  }

  // The owner's wait for the client: false once the call is cancelled or failed.
  bool ReserveRoomOrWait() {
    for (;;) {
      if (cancelled() || failed_.load()) return false;
      if (TryReserveRoom()) return true;
      WaitForOwnerEvent([this] { return HasRoom(); });
    }
  }

  void ReleaseRoom() {
    room_used_.fetch_sub(1);
    NotifyOwner();
  }

  // The owner sleeps until `ready` holds (checked again on each notification) or for
  // kWaitPoll at most, after which the caller looks at the cancellation token.
  template <typename Ready>
  void WaitForOwnerEvent(Ready ready) {
    std::unique_lock lock(owner_mutex_);
    owner_wake_.wait_for(lock, kWaitPoll, ready);
  }

  void NotifyOwner() {
    // Taking the mutex orders this after an owner that has checked its condition but
    // not yet started to wait, so the notification cannot fall between the two.
    { std::lock_guard lock(owner_mutex_); }
    owner_wake_.notify_all();
  }

  // Runs the points of `item`. False when the helper is to leave: the call is
  // cancelled or failed, the stream is broken, or a borrowed helper handed the rest of
  // the item back (no room in the stream, or another call waits for a worker).
  bool RunItem(const WorkItem& item, bool borrowed) {
    const bool backward = continuation_ == core::ContinuationDirection::kBackward;
    core::State start = item.start;
    for (std::size_t step = item.inner_begin; step < item.inner_end; ++step) {
      if (cancelled() || failed_.load()) return false;
      const std::size_t i = backward ? item.inner_end - 1 - (step - item.inner_begin) : step;
      if (borrowed) {
        // The rest from point i on: [i, end) forward, [begin, i] backward.
        if (service_->pool.HasWaitingTasks() || !TryReserveRoom()) {
          HandBack(backward ? WorkItem{item.outer_index, item.inner_begin, i + 1, start}
                            : WorkItem{item.outer_index, i, item.inner_end, start});
          return false;
        }
      } else if (!ReserveRoomOrWait()) {
        return false;
      }
      v1::SweepPoint point;
      std::optional<core::State> strobe;
      try {
        strobe = SolvePoint(item.outer_index, i, start, &point);
      } catch (...) {
        ReleaseRoom();
        throw;
      }
      if (point.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
        ReleaseRoom();
        return false;
      }
      start = strobe.value_or(base_.initial_state);
      std::lock_guard lock(order_mutex_);
      // Assigned here, in stream order, so that `completed` rises by one per message.
      point.set_completed(++completed_);
      if (point.cache_hit()) ++cache_hits_;
      // Never waits: the point holds room in the queue. The room goes back when the
      // message is written (OnWriteDone); a broken stream no longer needs it.
      if (!Write(std::move(point))) return false;
    }
    return true;
  }

  // Fills `point`; returns the state continuation starts its successor from, if any.
  std::optional<core::State> SolvePoint(std::size_t o, std::size_t i, const core::State& start,
                                        v1::SweepPoint* point) {
    point->set_index(o * inner_count_ + i);
    point->set_inner_index(i);
    point->set_outer_index(o);
    point->set_inner_value(inner_.values[i]);
    point->set_outer_value(outer_ ? outer_->values[o] : 0.0);
    point->set_total(total_);
    core::GearPairSpec gear_pair;
    core::LoadingSpec loading;
    std::vector<FieldRename> renames;
    PointSpecs(o, i, &gear_pair, &loading, &renames);
    core::ResolvedModel resolved;
    try {
      resolved = core::ResolveModel(gear_pair, loading, base_.damping_law);
    } catch (const core::InvalidInputError& error) {
      point->set_valid(false);
      point->set_error(DescribeViolations(ToProtoViolations(error, renames)));
      return std::nullopt;
    }
    core::SteadyStateOptions options = options_;
    options.initial_state = start;
    const std::string key =
        SteadyStateCacheKey(resolved.model, options, service_->cache_salt);
    // Options that core rejects throw here and fail the whole call (they are the same
    // for every point, so this happens before any point is written).
    const SteadyLookup lookup = SolveSteadyStateCached(&service_->cache, key, resolved.model,
                                                       options, &cancel_token());
    const v1::SteadyStateResponse& r = lookup.result;
    point->set_valid(true);
    point->set_cache_key(key);
    point->set_cache_hit(lookup.cache_hit);
    point->set_outcome(r.outcome());
    point->set_periods_to_converge(r.periods_to_converge());
    point->set_multiplicity(r.multiplicity());
    *point->mutable_poincare_points() = r.poincare_points();
    *point->mutable_metrics() = r.metrics();
    if (r.outcome() != v1::STEADY_OUTCOME_CONVERGED || r.poincare_points().empty()) {
      return std::nullopt;
    }
    const v1::StrobePoint& last = r.poincare_points(r.poincare_points_size() - 1);
    return core::State{last.x_m(), last.v_m_s()};
  }

  void CompleteSweep() {
    grpc::Status status;
    if (first_error_) {
      status = ToGrpcStatus(first_error_);
    } else if (cancelled()) {
      status = grpc::Status(grpc::StatusCode::CANCELLED, "the sweep was cancelled");
    }
    log_.set_cache(std::to_string(cache_hits_) + "/" + std::to_string(completed_));
    log_.set_detail("points=" + std::to_string(completed_) + "/" + std::to_string(total_));
    Complete(std::move(status));
  }

  // The last access to this object: it may be deleted as soon as Finish runs.
  void Complete(grpc::Status status) {
    log_.Write(status);
    FinishWhenWritten(std::move(status));
  }

  ServiceContext* const service_;
  RequestLog log_;
  ModelInputs base_;
  core::SweepAxis inner_;
  std::optional<core::SweepAxis> outer_;
  core::ContinuationDirection continuation_ = core::ContinuationDirection::kNone;
  core::SteadyStateOptions options_;
  std::size_t inner_count_ = 0;
  std::size_t outer_count_ = 0;
  std::uint64_t total_ = 0;
  std::vector<WorkItem> work_;
  int max_helpers_ = 1;

  std::atomic<std::size_t> next_item_{0};
  std::mutex items_mutex_;
  std::vector<WorkItem> handed_back_;  // guarded by items_mutex_
  std::atomic<int> active_helpers_{0};
  std::atomic<std::size_t> room_used_{0};  // see HasRoom
  std::mutex owner_mutex_;                 // for owner_wake_ only
  std::condition_variable owner_wake_;     // room, or a borrowed helper leaving
  std::atomic<bool> failed_{false};
  std::mutex error_mutex_;
  std::exception_ptr first_error_;  // guarded by error_mutex_ until the last helper
  std::mutex order_mutex_;
  std::uint64_t completed_ = 0;  // guarded by order_mutex_
  std::uint64_t cache_hits_ = 0;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSweepCall(ServiceContext* service,
                                                         const v1::SweepRequest& request) {
  return new SweepCall(service, request);
}

}  // namespace gearrattle::server
