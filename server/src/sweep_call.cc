// Sweep: steady states over a 1-D or 2-D grid, streamed point by point as they finish.
//
// The grid, its checks, the continuation order and each point's inputs are core's
// SweepPlan, the same that core::RunSweep runs, so the numbers are RunSweep's; the
// SweepExecutor (sweep_executor.h) shares the work among the service's workers. This
// call adds what only the service has: each point is solved through the steady-state
// cache (single flight with SteadyState calls; the start state is part of the key, so a
// cached point is exactly the point continuation would compute), and written to the
// stream. A point whose inputs the model rejects is streamed with its violations like
// any other; only a malformed request is rejected whole.
//
// Cache entries are shared with SteadyState: the same key and the same value, so a
// point's cache_key can be passed on to SteadyState with the point's inputs. A point
// reads only the result section of the value (steady_value.h), never the orbit.
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/model.h"
#include "gearrattle/sweep_plan.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/request_log.h"
#include "src/status.h"
#include "src/steady_cache.h"
#include "src/stream_writer.h"
#include "src/sweep_executor.h"

namespace gearrattle::server {
namespace {

// Points are small (a few hundred bytes); a few per helper keeps them flowing.
constexpr std::size_t kQueuedPoints = 16;

class SweepCall final : public StreamWriter<v1::SweepPoint>, private SweepExecutor::Call {
 public:
  SweepCall(ServiceContext* service, const v1::SweepRequest& request)
      // One message more than points reserve room for: a slot goes back in OnWriteDone
      // just before StreamWriter pops its message, so a write never waits for the client.
      : StreamWriter(&service->tracker, kQueuedPoints + 1),
        service_(service),
        log_("Sweep", service->metrics) {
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
    const int max_helpers =
        service_->max_sweep_threads > 0 ? service_->max_sweep_threads : service_->pool.threads();
    executor_.emplace(&*plan_, &service_->pool, max_helpers, kQueuedPoints,
                      static_cast<SweepExecutor::Call*>(this));
    if (!executor_->Start()) Complete(PoolFullStatus());
  }

  // Each message written gives back the room its point reserved. First, since the base
  // class may finish the call, after which this object may be gone.
  void OnWriteDone(bool ok) override {
    executor_->ReleaseRoom();
    StreamWriter::OnWriteDone(ok);
  }

 private:
  void Prepare(const v1::SweepRequest& request) {
    const ModelInputs base = FromProto(request.model());
    core::SweepSpec spec = ToSweepSpec(request, base);
    // The grid is counted before anything is built from it.
    CheckSweepLimits(spec, service_->limits);
    // The options, initial state and solver are the same for every point: checked (by
    // the plan) and held to the limits before any point is keyed.
    plan_.emplace(std::move(spec));
    CheckSteadyLimits(plan_->spec().steady, service_->limits);
    total_ = plan_->selected_size();
  }

  bool cancelled() const override { return StreamWriter::cancelled(); }

  Outcome SolveAndWrite(const core::SweepPointInputs& inputs) override {
    v1::SweepPoint point;
    point.set_index(inputs.index);
    point.set_inner_index(inputs.inner_index);
    point.set_outer_index(inputs.outer_index);
    point.set_inner_value(inputs.inner_value);
    point.set_outer_value(inputs.outer_value);
    point.set_total(total_);
    Outcome outcome;
    core::ResolvedModel resolved;
    try {
      resolved = core::ResolveModel(inputs.gear_pair, inputs.loading, inputs.damping_law);
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point.mutable_invalid());
      outcome.written = Send(std::move(point));
      return outcome;
    }
    const std::string key =
        SteadyStateCacheKey(resolved.model, inputs.steady, service_->cache_salt);
    SteadyLookup lookup = SolveSteadyStateCached(&service_->cache, key, resolved.model,
                                                 inputs.steady, &cancel_token(), service_->metrics);
    const v1::SteadyResult& result = lookup.result;
    if (result.outcome() == v1::STEADY_OUTCOME_CANCELLED) return outcome;
    if (result.converged() && result.has_strobe()) {
      outcome.next_start = core::State{result.strobe().x_m(), result.strobe().v_m_s()};
    }
    point.set_cache_key(key);
    point.set_cache_hit(lookup.cache_hit);
    *point.mutable_result() = std::move(lookup.result);
    outcome.written = Send(std::move(point));
    return outcome;
  }

  // Writes in stream order, so that `completed` rises by one per message. Never waits:
  // the point holds room in the queue.
  bool Send(v1::SweepPoint point) {
    std::lock_guard lock(order_mutex_);
    point.set_completed(++completed_);
    if (point.cache_hit()) ++cache_hits_;
    return Write(std::move(point));
  }

  void Finished(std::exception_ptr error) override {
    grpc::Status status;
    if (error) {
      status = ToGrpcStatus(error);
    } else if (StreamWriter::cancelled()) {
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
  std::optional<core::SweepPlan> plan_;
  std::optional<SweepExecutor> executor_;
  std::uint64_t total_ = 0;
  std::mutex order_mutex_;
  std::uint64_t completed_ = 0;  // guarded by order_mutex_
  std::uint64_t cache_hits_ = 0;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSweepCall(ServiceContext* service,
                                                         const v1::SweepRequest& request) {
  if (request.has_system()) return StartSystemSweepCall(service, request);
  return new SweepCall(service, request);
}

}  // namespace gearrattle::server
