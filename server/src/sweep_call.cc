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
// call waits for one (after its current work item: a point, or a whole line under
// continuation). A big sweep thus uses a quiet server fully but never queues ahead
// of, or holds workers away from, other calls.
//
// Cache entries are shared with SteadyState: the same key and the same value (orbit
// included), so a point's cache_key can be passed on to SteadyState with the point's
// inputs. The cost is the orbit's storage for each point (about
// samples_per_period * 50 bytes); lower options.samples_per_period for very large grids.
#include <atomic>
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

struct WorkItem {
  std::size_t outer_index;
  std::size_t inner_begin;
  std::size_t inner_end;  // exclusive
};

class SweepCall final : public StreamWriter<v1::SweepPoint> {
 public:
  SweepCall(ServiceContext* service, const v1::SweepRequest& request)
      : StreamWriter(&service->tracker, kQueuedPoints), service_(service), log_("Sweep") {
    if (!admitted()) {
      Complete(grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down"));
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
      Complete(ToGrpcStatus(std::make_exception_ptr(ServiceError(
          ServiceError::Kind::kCapacity, "all solver workers are busy and the queue is full"))));
    }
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
    // The points' answers carry no orbit, but it is computed and cached all the same
    // (see the top of this file); keep_orbit_samples is not part of the key.
    CheckSteadyLimits(options_, service_->limits);
    inner_count_ = inner_.values.size();
    outer_count_ = outer_ ? outer_->values.size() : 1;
    total_ = static_cast<std::uint64_t>(inner_count_) * outer_count_;
    CheckSweepLimits(total_, service_->limits);

    for (std::size_t o = 0; o < outer_count_; ++o) {
      if (continuation_ == core::ContinuationDirection::kNone) {
        for (std::size_t i = 0; i < inner_count_; ++i) work_.push_back({o, i, i + 1});
      } else {
        work_.push_back({o, 0, inner_count_});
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
  // leaves when other calls wait for a worker. The last one out finishes the call.
  void RunHelper(bool borrowed) {
    for (;;) {
      if (cancelled() || failed_.load()) break;
      if (borrowed && service_->pool.HasWaitingTasks()) break;
      const std::size_t item = next_item_.fetch_add(1);
      if (item >= work_.size()) break;
      Recruit();
      try {
        RunItem(work_[item]);
      } catch (...) {
        std::lock_guard lock(error_mutex_);
        if (!first_error_) first_error_ = std::current_exception();
        failed_ = true;
      }
    }
    if (active_helpers_.fetch_sub(1) == 1) CompleteSweep();
  }

  // Borrows one more idle worker while there is work nobody has taken.
  void Recruit() {
    if (next_item_.load() >= work_.size()) return;
    if (active_helpers_.fetch_add(1) >= max_helpers_ ||
        !service_->pool.TrySubmitIfIdle([this] { RunHelper(/*borrowed=*/true); })) {
      // The caller is a helper itself, so the count cannot reach zero here.
      active_helpers_.fetch_sub(1);
    }
  }

  void RunItem(const WorkItem& item) {
    const bool backward = continuation_ == core::ContinuationDirection::kBackward;
    core::State start = base_.initial_state;
    for (std::size_t step = item.inner_begin; step < item.inner_end; ++step) {
      if (cancelled() || failed_.load()) return;
      const std::size_t i = backward ? item.inner_end - 1 - (step - item.inner_begin) : step;
      v1::SweepPoint point;
      const std::optional<core::State> strobe = SolvePoint(item.outer_index, i, start, &point);
      if (point.outcome() == v1::STEADY_OUTCOME_CANCELLED) return;
      start = strobe.value_or(base_.initial_state);
      std::lock_guard lock(order_mutex_);
      // Assigned here, in stream order, so that `completed` rises by one per message.
      point.set_completed(++completed_);
      if (point.cache_hit()) ++cache_hits_;
      if (!Write(std::move(point))) return;
    }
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
  std::atomic<int> active_helpers_{0};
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
