// Gearbox: the steady states of several loose gears on one excited shaft, one message
// per gear as it finishes (in finishing order, each naming its index), then the totals.
//
// Each gear is a steady state through the same cache as SteadyState and Sweep (same key,
// same value), so a gear already computed by either is served from it. The gears are
// independent: the call's own worker takes them one by one and borrows workers that are
// idle at that moment (as a Sweep does), so a gearbox uses a quiet server fully without
// queueing ahead of other calls. The outgoing queue holds every gear's message and the
// totals, so no worker ever waits for the client.
//
// A gear whose inputs the model rejects is streamed with its violations (its fields as
// core names them, under model.*) and left out of the totals; a malformed request (an
// unknown enum, bad options, too many gears) is rejected whole.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cache/cache_key.h"
#include "gearrattle/orbit_metrics.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_stream_call.h"
#include "src/steady_cache.h"

namespace gearrattle::server {
namespace {

using core::FieldViolation;
using core::InvalidInputError;

// One gear as prepared on the gRPC thread: its inputs (the model resolved later, on a
// worker, so that a rejected gear becomes its own message).
struct PreparedGear {
  std::string name;
  ModelInputs inputs;
  core::SteadyStateOptions options;
};

// "model.damping" of gear 2 -> "gears[2].model.damping".
InvalidInputError UnderGear(std::size_t index, const InvalidInputError& error) {
  std::vector<FieldViolation> violations = error.violations();
  for (FieldViolation& v : violations) v.field = "gears[" + std::to_string(index) + "]." + v.field;
  return InvalidInputError(std::move(violations));
}

class GearboxCall final : public PooledStreamCall<v1::GearboxResponse> {
 public:
  GearboxCall(ServiceContext* service, const v1::GearboxRequest& request)
      // Room for every gear and the totals: writes never wait (limits.max_gearbox_gears).
      : PooledStreamCall(service, "Gearbox",
                         static_cast<std::size_t>(request.gears_size()) + 1) {
    Start([&] { Prepare(request); });
  }

 private:
  void Prepare(const v1::GearboxRequest& request) {
    CheckGearboxLimits(static_cast<std::uint64_t>(request.gears_size()), service()->limits);
    std::vector<FieldViolation> violations;
    if (request.gears().empty()) {
      violations.push_back({"gears", "empty", "at least one gear", {}});
    }
    for (int i = 0; i < request.gears_size(); ++i) {
      const v1::GearboxGear& gear = request.gears(i);
      const auto index = static_cast<std::size_t>(i);
      const std::string name = gear.name().empty() ? "gear " + std::to_string(i) : gear.name();
      if (std::any_of(gears_.begin(), gears_.end(),
                      [&](const PreparedGear& g) { return g.name == name; })) {
        violations.push_back({"gears[" + std::to_string(i) + "].name", name,
                              "a name no other gear has", {}});
      }
      try {
        PreparedGear prepared{name, FromProto(gear.model()), {}};
        // Kept whole (samples and envelopes), though only the metrics are streamed: the
        // gears fill the cache that SteadyState answers from.
        prepared.options = ToSteadyStateOptions(request.options(), prepared.inputs);
        gears_.push_back(std::move(prepared));
      } catch (const InvalidInputError& error) {
        const InvalidInputError moved = UnderGear(index, error);
        violations.insert(violations.end(), moved.violations().begin(), moved.violations().end());
        gears_.push_back({name, {}, {}});  // keeps the indices; the request fails anyway
      }
    }
    if (!violations.empty()) throw InvalidInputError(std::move(violations));
    // The options (and the solver, the initial state) are checked once per gear here:
    // a bad one is the request's fault, not a gear's; then held to the limits.
    core::ViolationCollector checks;
    for (const PreparedGear& gear : gears_) gear.options.CheckInto(&checks);
    checks.ThrowIfAny();
    CheckSteadyLimits(gears_.front().options, service()->limits);
    recorded_.resize(gears_.size());
  }

  grpc::Status Compute() override {
    const int wanted = std::min(static_cast<int>(gears_.size()) - 1, service()->pool.threads() - 1);
    for (int i = 0; i < wanted; ++i) {
      Join();
      if (!service()->pool.TrySubmitIfIdle([this] { Work(); Leave(); })) {
        Leave();
        break;
      }
    }
    Work();
    {
      std::unique_lock lock(helpers_mutex_);
      helpers_left_.wait(lock, [this] { return helpers_ == 0; });
    }
    log().set_cache(std::to_string(cache_hits_.load()) + "/" + std::to_string(gears_.size()));
    if (error_) std::rethrow_exception(error_);
    if (cancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "the gearbox was cancelled");
    v1::GearboxResponse last;
    *last.mutable_total() = Totals();
    Write(std::move(last));
    return grpc::Status::OK;
  }

  void Join() {
    std::lock_guard lock(helpers_mutex_);
    ++helpers_;
  }
  void Leave() {
    {
      std::lock_guard lock(helpers_mutex_);
      --helpers_;
    }
    helpers_left_.notify_all();
  }

  // Takes gears until none is left (or the call stops); the first exception stops all.
  void Work() {
    for (std::size_t i = next_.fetch_add(1); i < gears_.size(); i = next_.fetch_add(1)) {
      if (cancelled() || failed_.load()) return;
      try {
        Solve(i);
      } catch (...) {
        std::lock_guard lock(helpers_mutex_);
        if (!error_) error_ = std::current_exception();
        failed_ = true;
        return;
      }
    }
  }

  void Solve(std::size_t index) {
    const PreparedGear& gear = gears_[index];
    v1::GearboxResponse message;
    v1::GearResult* out = message.mutable_gear();
    out->set_index(index);
    out->set_name(gear.name);
    ResolvedInputs resolved;
    resolved.inputs = gear.inputs;
    try {
      resolved.resolved = core::ResolveModel(gear.inputs.gear_pair, gear.inputs.loading,
                                             gear.inputs.damping_law);
      core::ValidateSteadyState(resolved.resolved.model, gear.options);
    } catch (const InvalidInputError& error) {
      ToProto(error.violations(), out->mutable_invalid());
      Write(std::move(message));
      return;
    }
    ToProto(resolved, out->mutable_model());
    const std::string key =
        SteadyStateCacheKey(resolved.resolved.model, gear.options, service()->cache_salt);
    SteadyLookup lookup = SolveSteadyStateCached(&service()->cache, key, resolved.resolved.model,
                                                 gear.options, &cancel_token(),
                                                 service()->metrics);
    if (lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED) return;
    out->set_cache_key(key);
    out->set_cache_hit(lookup.cache_hit);
    if (lookup.cache_hit) ++cache_hits_;
    Record(index, lookup.result);
    *out->mutable_result() = std::move(lookup.result);
    Write(std::move(message));
  }

  // Keeps a gear's metrics for the totals: a periodic one's exact metrics, one that did
  // not settle by its averaged metrics with their standard errors (rattle is often
  // chaotic; counted apart in `averaged`).
  void Record(std::size_t index, const v1::SteadyResult& result) {
    if (result.outcome() != v1::STEADY_OUTCOME_CONVERGED &&
        result.outcome() != v1::STEADY_OUTCOME_NOT_CONVERGED) {
      return;
    }
    std::lock_guard lock(totals_mutex_);
    recorded_[index] = Contribution{result.converged(), result.metrics(), result.uncertainty(),
                                    result.metrics_basis() == v1::METRICS_BASIS_AVERAGED};
  }

  // The totals, summed in the order of the request's gears, not in the order the workers
  // finished them: the same request gives the same doubles whatever the threads did.
  v1::GearboxTotal Totals() {
    std::lock_guard lock(totals_mutex_);
    v1::GearboxTotal t;
    double loudest_energy_rate_w = 0.0;
    double rate2 = 0.0, energy2 = 0.0, input2 = 0.0, dissipated2 = 0.0;  // squared errors
    for (std::size_t i = 0; i < recorded_.size(); ++i) {
      if (!recorded_[i]) continue;
      const v1::OrbitMetrics& m = recorded_[i]->metrics;
      const v1::MetricsUncertainty& u = recorded_[i]->uncertainty;
      if (recorded_[i]->averaged) t.set_averaged(t.averaged() + 1);
      rate2 += u.impact_rate_driving_hz_uncertainty() * u.impact_rate_driving_hz_uncertainty() +
               u.impact_rate_driven_hz_uncertainty() * u.impact_rate_driven_hz_uncertainty();
      energy2 += u.impact_energy_rate_w_uncertainty() * u.impact_energy_rate_w_uncertainty();
      input2 += u.input_power_w_uncertainty() * u.input_power_w_uncertainty();
      dissipated2 += u.dissipated_power_w_uncertainty() * u.dissipated_power_w_uncertainty();
      t.set_included(t.included() + 1);
      if (recorded_[i]->converged) t.set_converged(t.converged() + 1);
      t.set_impact_rate_hz(t.impact_rate_hz() + m.impact_rate_driving_hz() +
                           m.impact_rate_driven_hz());
      t.set_impact_energy_rate_w(t.impact_energy_rate_w() + m.impact_energy_rate_w());
      t.set_input_power_w(t.input_power_w() + m.input_power_w());
      t.set_dissipated_power_w(t.dissipated_power_w() + m.dissipated_power_w());
      if (m.impact_energy_rate_w() > loudest_energy_rate_w) {
        loudest_energy_rate_w = m.impact_energy_rate_w();
        t.set_loudest_gear(gears_[i].name);
      }
    }
    t.set_gears(gears_.size());
    t.set_rattle_index(core::RattleIndex(t.impact_energy_rate_w()));
    t.set_metrics_basis(t.averaged() > 0 ? v1::METRICS_BASIS_AVERAGED : v1::METRICS_BASIS_PERIODIC);
    t.set_impact_rate_hz_uncertainty(std::sqrt(rate2));
    t.set_impact_energy_rate_w_uncertainty(std::sqrt(energy2));
    t.set_input_power_w_uncertainty(std::sqrt(input2));
    t.set_dissipated_power_w_uncertainty(std::sqrt(dissipated2));
    // d(10 log10(1 + P / P0)) / dP = 10 / (ln 10 (P0 + P)), P0 = 1 pW.
    t.set_rattle_index_uncertainty(10.0 / std::log(10.0) * std::sqrt(energy2) /
                                   (1e-12 + t.impact_energy_rate_w()));
    return t;
  }

  std::vector<PreparedGear> gears_;
  std::atomic<std::size_t> next_{0};
  std::atomic<std::uint64_t> cache_hits_{0};
  std::atomic<bool> failed_{false};

  std::mutex helpers_mutex_;
  std::condition_variable helpers_left_;
  int helpers_ = 0;             // borrowed workers still running; guarded by helpers_mutex_
  std::exception_ptr error_;    // guarded by helpers_mutex_

  // What each gear adds to the totals, by request index; guarded by totals_mutex_.
  struct Contribution {
    bool converged;
    v1::OrbitMetrics metrics;
    v1::MetricsUncertainty uncertainty;
    bool averaged;
  };
  std::mutex totals_mutex_;
  std::vector<std::optional<Contribution>> recorded_;
};

}  // namespace

grpc::ServerWriteReactor<v1::GearboxResponse>* StartGearboxCall(
    ServiceContext* service, const v1::GearboxRequest& request) {
  return new GearboxCall(service, request);
}

}  // namespace gearrattle::server
