#include "orbit_observer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gearrattle::core {

double RattleIndex(double impact_energy_rate_w) {
  // The reference: 1 pW, that of sound power levels (the index is a level of the impact
  // energy rate, not a sound power; docs/rattle.md).
  constexpr double kRattleReferencePower = 1e-12;
  return 10.0 * std::log10(1.0 + impact_energy_rate_w / kRattleReferencePower);
}

ImpactStatus ImpactStatusOf(const OrbitMetrics& m) {
  const bool touched_driving = m.fraction_driving_contact > 0.0 || m.entries_driving > 0;
  const bool touched_driven = m.fraction_driven_contact > 0.0 || m.entries_driven > 0;
  const bool left_contact = m.fraction_free_flight > 0.0 || m.entries_driving + m.entries_driven > 0;
  if (touched_driving && touched_driven) return ImpactStatus::kDoubleSided;
  if (!touched_driving && !touched_driven) return ImpactStatus::kNoContact;
  if (!left_contact) return ImpactStatus::kNonImpact;
  return touched_driving ? ImpactStatus::kSingleSidedDriving : ImpactStatus::kSingleSidedDriven;
}

std::string_view ToString(MetricsBasis basis) {
  return basis == MetricsBasis::kPeriodic ? "periodic" : "averaged";
}

}  // namespace gearrattle::core

namespace gearrattle::core::internal {

OrbitObserver::OrbitObserver(const Model& model, double duration, int sample_count,
                             bool keep_samples, bool with_tangent)
    : model_(model), duration_(duration), sample_count_(sample_count),
      keep_samples_(keep_samples), with_tangent_(with_tangent) {
  metrics_.duration_s = duration;
  metrics_.grazing_margin_m = model.half_backlash_m;  // "at least b" until a turning point says less
  if (keep_samples_) samples_.reserve(static_cast<std::size_t>(sample_count) + 1);
}

double OrbitObserver::NextSampleTime() const {
  if (next_sample_ >= sample_count_) return std::numeric_limits<double>::infinity();
  return duration_ * next_sample_ / sample_count_;
}

void OrbitObserver::OnSample(const Sample& sample) {
  ++next_sample_;
  sum_x2_ += sample.x_m * sample.x_m;
  sum_a2_ += sample.a_m_s2 * sample.a_m_s2;
  ++rms_count_;
  Consider(sample);
  if (keep_samples_) samples_.push_back(sample);
}

void OrbitObserver::AddClosingSample(const Sample& sample) {
  Consider(sample);
  if (keep_samples_) samples_.push_back(sample);
}

void OrbitObserver::OnContactEvent(const ContactEvent& event) {
  events_.push_back(event);
  if (event.transition != ContactTransition::kEnter) return;
  if (event.side == ContactSide::kDriving) {
    ++metrics_.entries_driving;
    metrics_.impact_velocities_driving_m_s.push_back(event.v_m_s);
  } else {
    ++metrics_.entries_driven;
    metrics_.impact_velocities_driven_m_s.push_back(event.v_m_s);
  }
}

void OrbitObserver::OnArc(Region region, double t_begin, double t_end) {
  time_in_[SideSign(region) + 1] += t_end - t_begin;
}

void OrbitObserver::Consider(const Sample& s) {
  if (!have_extremes_) {
    metrics_.x_max_m = metrics_.x_min_m = s.x_m;
    metrics_.a_max_m_s2 = metrics_.a_min_m_s2 = s.a_m_s2;
    metrics_.t_x_max_s = metrics_.t_x_min_s = metrics_.t_a_max_s = metrics_.t_a_min_s = s.t_s;
    have_extremes_ = true;
  }
  if (s.x_m > metrics_.x_max_m) { metrics_.x_max_m = s.x_m; metrics_.t_x_max_s = s.t_s; }
  if (s.x_m < metrics_.x_min_m) { metrics_.x_min_m = s.x_m; metrics_.t_x_min_s = s.t_s; }
  if (s.a_m_s2 > metrics_.a_max_m_s2) { metrics_.a_max_m_s2 = s.a_m_s2; metrics_.t_a_max_s = s.t_s; }
  if (s.a_m_s2 < metrics_.a_min_m_s2) { metrics_.a_min_m_s2 = s.a_m_s2; metrics_.t_a_min_s = s.t_s; }
  metrics_.peak_damping_force_n =
      std::max(metrics_.peak_damping_force_n, std::abs(s.damping_force_n));
  metrics_.peak_stiffness_force_n =
      std::max(metrics_.peak_stiffness_force_n, std::abs(s.stiffness_force_n));
}

// A turning point of x: how far it stays from the boundary |x| = b nearest to it. A free
// flight that almost touches, or a contact that almost separates, is this close to a
// change of the orbit's arc sequence; so is an arc that only just happens (a contact
// barely entered, a free flight barely begun), whose turning point lies just past the
// boundary it crossed. Turning points far from both boundaries do not lower the margin.
void OrbitObserver::ConsiderGrazing(const Sample& extremum) {
  const double distance = std::abs(std::abs(extremum.x_m) - model_.half_backlash_m);
  metrics_.grazing_margin_m = std::min(metrics_.grazing_margin_m, distance);
}

void OrbitObserver::OnCriticalPoint(CriticalKind kind, const Sample& sample, bool is_maximum) {
  Consider(sample);
  switch (kind) {
    case CriticalKind::kXExtremum:
      metrics_.x_envelope.push_back({sample.t_s, sample.x_m, is_maximum});
      ConsiderGrazing(sample);
      break;
    case CriticalKind::kAExtremum:
      metrics_.a_envelope.push_back({sample.t_s, sample.a_m_s2, is_maximum});
      break;
    case CriticalKind::kArcEnd:
      pending_arc_end_ = sample;
      break;
    case CriticalKind::kArcStart:
      // A jump of x'' at a switch (non-linear damping) adds both one-sided limits.
      // Only where the damping changes across the switch: elsewhere (period boundaries,
      // every switch under linear damping) the two values are one acceleration that may
      // differ in its last bit.
      if (pending_arc_end_ &&
          model_.DampingIn(pending_arc_end_->region) != model_.DampingIn(sample.region)) {
        const double before = pending_arc_end_->a_m_s2;
        const double after = sample.a_m_s2;
        metrics_.a_envelope.push_back({sample.t_s, before, before > after});
        metrics_.a_envelope.push_back({sample.t_s, after, after > before});
      }
      pending_arc_end_.reset();
      break;
    case CriticalKind::kVExtremum:
      break;  // already considered for the peak damping force
  }
}

void OrbitObserver::FinishRattle() {
  OrbitMetrics& m = metrics_;
  if (!(duration_ > 0.0)) return;
  m.impact_rate_driving_hz = m.entries_driving / duration_;
  m.impact_rate_driven_hz = m.entries_driven / duration_;
  double sum_v2 = 0.0;
  int impacts = 0;
  for (const auto* velocities : {&m.impact_velocities_driving_m_s, &m.impact_velocities_driven_m_s}) {
    for (double v : *velocities) {
      sum_v2 += v * v;
      m.impact_velocity_max_m_s = std::max(m.impact_velocity_max_m_s, std::abs(v));
      ++impacts;
    }
  }
  if (impacts > 0) m.impact_velocity_rms_m_s = std::sqrt(sum_v2 / impacts);
  m.impact_energy_rate_w = 0.5 * model_.mass_kg * sum_v2 / duration_;
  m.input_power_w = input_work_ / duration_;
  m.dissipated_power_w = dissipated_ / duration_;
  m.rattle_index = RattleIndex(m.impact_energy_rate_w);
}

OrbitMetrics OrbitObserver::Finish() {
  OrbitMetrics& m = metrics_;
  const double total = time_in_[0] + time_in_[1] + time_in_[2];
  if (total > 0.0) {
    m.fraction_driven_contact = time_in_[0] / total;
    m.fraction_free_flight = time_in_[1] / total;
    m.fraction_driving_contact = time_in_[2] / total;
  }
  if (rms_count_ > 0) {
    m.x_rms_m = std::sqrt(sum_x2_ / rms_count_);
    m.a_rms_m_s2 = std::sqrt(sum_a2_ / rms_count_);
  }
  FinishRattle();
  m.status = ImpactStatusOf(m);
  return m;
}

}  // namespace gearrattle::core::internal
