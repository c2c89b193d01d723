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
                             OrbitContents contents)
    : model_(model), duration_(duration), sample_count_(sample_count), contents_(contents),
      largest_stiffness_(model.mesh ? std::max(model.mesh->single_pair_n_per_m,
                                               model.mesh->double_pair_n_per_m)
                                    : model.stiffness_n_per_m) {
  metrics_.duration_s = duration;
  metrics_.grazing_margin_m = model.half_backlash_m;  // "at least b" until a turning point says less
  if (contents_.keep_samples) samples_.reserve(static_cast<std::size_t>(sample_count) + 1);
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
  if (contents_.keep_samples) samples_.push_back(sample);
}

void OrbitObserver::AddClosingSample(const Sample& sample) {
  Consider(sample);
  if (contents_.keep_samples) samples_.push_back(sample);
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
  // A tie goes to the earlier time, whatever order the points come in (the deferred
  // searches of an observer without envelopes come after the period's samples).
  auto record = [&s](double value, int sign, double* best, double* t_best) {
    if (sign * value > sign * *best || (value == *best && s.t_s < *t_best)) {
      *best = value;
      *t_best = s.t_s;
    }
  };
  record(s.x_m, +1, &metrics_.x_max_m, &metrics_.t_x_max_s);
  record(s.x_m, -1, &metrics_.x_min_m, &metrics_.t_x_min_s);
  record(s.a_m_s2, +1, &metrics_.a_max_m_s2, &metrics_.t_a_max_s);
  record(s.a_m_s2, -1, &metrics_.a_min_m_s2, &metrics_.t_a_min_s);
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
      if (contents_.with_envelopes) {
        metrics_.x_envelope.push_back({sample.t_s, sample.x_m, is_maximum});
      }
      ConsiderGrazing(sample);
      break;
    case CriticalKind::kAExtremum:
      if (contents_.with_envelopes) {
        metrics_.a_envelope.push_back({sample.t_s, sample.a_m_s2, is_maximum});
      }
      break;
    case CriticalKind::kArcEnd:
      pending_arc_end_ = sample;
      break;
    case CriticalKind::kArcStart:
      // A jump of x'' at a switch (non-linear damping) adds both one-sided limits.
      // Only where the damping changes across the switch: elsewhere (period boundaries,
      // every switch under linear damping) the two values are one acceleration that may
      // differ in its last bit.
      if (contents_.with_envelopes && pending_arc_end_ &&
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

// Without the envelopes a critical point matters only if it can set a new extreme of x
// or a, a larger peak force, or a smaller grazing margin (a turning point of x only).
// The ranges hold the point with room to spare (PaddedRange), so a point skipped here
// lies strictly inside what was seen: it cannot even tie. With ties going to the
// earlier time (Consider), the order the searches come in does not matter either.
bool OrbitObserver::CriticalPointsCouldMatter(Region region, const MotionRanges& r) const {
  if (contents_.with_envelopes || !have_extremes_) return true;
  const OrbitMetrics& m = metrics_;
  const double b = model_.half_backlash_m;
  const bool inside_extremes = r.x.hi <= m.x_max_m && r.x.lo >= m.x_min_m &&
                               r.a.hi <= m.a_max_m_s2 && r.a.lo >= m.a_min_m_s2;
  const double speed = std::max(std::abs(r.v.lo), std::abs(r.v.hi));
  const bool below_damping_peak = model_.DampingIn(region) * speed <= m.peak_damping_force_n;
  const int side = SideSign(region);
  // The spring force is k (x - side b) in contact: bounded at one end of the range.
  const double penetration =
      side == 0 ? 0.0 : std::max(std::abs(r.x.hi - side * b), std::abs(r.x.lo - side * b));
  const bool below_spring_peak = largest_stiffness_ * penetration <= m.peak_stiffness_force_n;
  // | |x| - b | over [lo, hi]: zero if the range holds a boundary, else least at an end.
  auto distance = [b](double x) { return std::abs(std::abs(x) - b); };
  const bool holds_boundary = (r.x.lo <= b && r.x.hi >= b) || (r.x.lo <= -b && r.x.hi >= -b);
  const double nearest = holds_boundary ? 0.0 : std::min(distance(r.x.lo), distance(r.x.hi));
  const bool beyond_margin = !r.x_turning_point || nearest >= m.grazing_margin_m;
  return !(inside_extremes && below_damping_peak && below_spring_peak && beyond_margin);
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
