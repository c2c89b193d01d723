#include "averaged_orbit.h"

#include <algorithm>
#include <cmath>

#include "orbit_observer.h"

namespace gearrattle::core::internal {
namespace {

// One standard error of the mean of the batches' values.
template <typename Get>
double StandardError(const std::vector<OrbitMetrics>& batches, Get get) {
  const auto b = static_cast<double>(batches.size());
  if (batches.size() < 2) return 0.0;
  double mean = 0.0;
  for (const OrbitMetrics& m : batches) mean += get(m);
  mean /= b;
  double squares = 0.0;
  for (const OrbitMetrics& m : batches) squares += (get(m) - mean) * (get(m) - mean);
  return std::sqrt(squares / (b - 1.0) / b);
}

}  // namespace

AveragedOrbit CombineBatches(const std::vector<OrbitMetrics>& batches) {
  AveragedOrbit out;
  OrbitMetrics& m = out.metrics;
  const auto b = static_cast<double>(batches.size());
  if (batches.empty()) return out;
  m.x_max_m = m.a_max_m_s2 = -HUGE_VAL;
  m.x_min_m = m.a_min_m_s2 = HUGE_VAL;
  m.grazing_margin_m = HUGE_VAL;
  double x2 = 0.0, a2 = 0.0, v2 = 0.0, offset = 0.0;
  int impacts = 0;
  for (const OrbitMetrics& batch : batches) {
    m.entries_driving += batch.entries_driving;
    m.entries_driven += batch.entries_driven;
    m.fraction_driving_contact += batch.fraction_driving_contact / b;
    m.fraction_free_flight += batch.fraction_free_flight / b;
    m.fraction_driven_contact += batch.fraction_driven_contact / b;
    if (batch.x_max_m > m.x_max_m) m.x_max_m = batch.x_max_m, m.t_x_max_s = offset + batch.t_x_max_s;
    if (batch.x_min_m < m.x_min_m) m.x_min_m = batch.x_min_m, m.t_x_min_s = offset + batch.t_x_min_s;
    if (batch.a_max_m_s2 > m.a_max_m_s2) m.a_max_m_s2 = batch.a_max_m_s2, m.t_a_max_s = offset + batch.t_a_max_s;
    if (batch.a_min_m_s2 < m.a_min_m_s2) m.a_min_m_s2 = batch.a_min_m_s2, m.t_a_min_s = offset + batch.t_a_min_s;
    x2 += batch.x_rms_m * batch.x_rms_m / b;
    a2 += batch.a_rms_m_s2 * batch.a_rms_m_s2 / b;
    const int n = batch.entries_driving + batch.entries_driven;
    v2 += n * batch.impact_velocity_rms_m_s * batch.impact_velocity_rms_m_s;
    impacts += n;
    m.impact_velocity_max_m_s = std::max(m.impact_velocity_max_m_s, batch.impact_velocity_max_m_s);
    m.impact_rate_driving_hz += batch.impact_rate_driving_hz / b;
    m.impact_rate_driven_hz += batch.impact_rate_driven_hz / b;
    m.impact_energy_rate_w += batch.impact_energy_rate_w / b;
    m.input_power_w += batch.input_power_w / b;
    m.dissipated_power_w += batch.dissipated_power_w / b;
    m.grazing_margin_m = std::min(m.grazing_margin_m, batch.grazing_margin_m);
    m.peak_damping_force_n = std::max(m.peak_damping_force_n, batch.peak_damping_force_n);
    m.peak_stiffness_force_n = std::max(m.peak_stiffness_force_n, batch.peak_stiffness_force_n);
    m.duration_s += batch.duration_s;
    offset += batch.duration_s;
  }
  m.x_rms_m = std::sqrt(x2);
  m.a_rms_m_s2 = std::sqrt(a2);
  if (impacts > 0) m.impact_velocity_rms_m_s = std::sqrt(v2 / impacts);
  m.rattle_index = RattleIndex(m.impact_energy_rate_w);
  m.status = ImpactStatusOf(m);

  MetricsUncertainty& u = out.uncertainty;
  u.impact_rate_driving_hz = StandardError(batches, [](const OrbitMetrics& x) { return x.impact_rate_driving_hz; });
  u.impact_rate_driven_hz = StandardError(batches, [](const OrbitMetrics& x) { return x.impact_rate_driven_hz; });
  u.impact_velocity_rms_m_s = StandardError(batches, [](const OrbitMetrics& x) { return x.impact_velocity_rms_m_s; });
  u.impact_energy_rate_w = StandardError(batches, [](const OrbitMetrics& x) { return x.impact_energy_rate_w; });
  u.input_power_w = StandardError(batches, [](const OrbitMetrics& x) { return x.input_power_w; });
  u.dissipated_power_w = StandardError(batches, [](const OrbitMetrics& x) { return x.dissipated_power_w; });
  u.rattle_index = StandardError(batches, [](const OrbitMetrics& x) { return x.rattle_index; });
  return out;
}

RunOutcome AverageOrbit(const Model& model, Propagator* propagator, int batch_periods,
                        int samples_per_period, PhaseState* phase_state,
                        const CancellationToken* cancel, AveragedOrbit* out) {
  const double period = model.Period();
  std::vector<OrbitMetrics> batches;
  batches.reserve(kAveragingBatches);
  for (int b = 0; b < kAveragingBatches; ++b) {
    // A batch gives its metrics only: no monodromy, no envelopes.
    OrbitObserver batch(model, batch_periods * period, batch_periods * samples_per_period,
                        {.keep_samples = false, .with_tangent = false, .with_envelopes = false});
    for (int p = 0; p < batch_periods; ++p) {
      const RunOutcome outcome = propagator->Advance(p, 0.0, period, phase_state, &batch, cancel);
      if (outcome != RunOutcome::kCompleted) return outcome;
    }
    batch.AddClosingSample(SampleFromState(model, batch_periods * period, 0.0, *phase_state));
    batches.push_back(batch.Finish());
  }
  *out = CombineBatches(batches);
  out->periods = kAveragingBatches * batch_periods;
  return RunOutcome::kCompleted;
}

}  // namespace gearrattle::core::internal
