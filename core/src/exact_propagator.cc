// The piecewise-exact solver: closed forms in each region (free_flight_motion.h,
// contact_motion.h); the only numerics is locating the region switches and turning
// points, to a few ulps in time, by bracketing and a safeguarded root finder.
//
// Bracketing is what makes or breaks such a solver (a scan that only looks at signs of
// x -+ b misses grazing crossings, where the turning point of the motion just reaches
// the boundary). Every arc is cut into pieces on which v has at most one zero; the zero
// is found, which leaves sub-pieces on which x is monotone, and on a monotone piece a
// crossing shows as a sign change at its ends. In free flight the cuts are rigorous:
// v' = -(c_f/m) v + F/m, so at each zero of v the sign of v' is that of F and all zeros of
// v between two zeros of F cross the same way: there is at most one. The same argument
// with F' and F'' bounds the zeros of a and of the jerk, so the cuts are the zeros of F,
// F' and F'' (known in closed form). In contact the motion is a damped oscillation at
// w_d riding on the slow forced response; the cuts are spaced pi / (8 w_d), an eighth of
// the time between successive turning points of the oscillation.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "bracketed_root.h"
#include "contact_motion.h"
#include "free_flight_motion.h"
#include "propagator.h"

namespace gearrattle::core::internal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Halvings of a contact piece whose chord bound cannot yet exclude a hidden crossing;
// 2^-30 of the step is far below any bounce (contact phases last ~pi / w_d).
constexpr int kMaxContactSubdivisions = 30;

// Guard against a switching loop that makes no progress in time (it would mean a bug
// or a degenerate input, never a physical motion: contact phases last ~pi / w_d).
constexpr int kMaxArcsWithoutProgress = 64;

struct ArcEnd {
  double s = 0.0;         // arc length in time
  bool switched = false;  // a region boundary was crossed at s
  Region next_region = Region::kFreeFlight;
  Kinematics at_end;
};

class ExactPropagator final : public Propagator {
 public:
  explicit ExactPropagator(const Model& model)
      : model_(model),
        contact_(model),
        period_(model.Period()),
        contact_step_(std::min(std::numbers::pi / (8.0 * contact_.damped_frequency),
                               model.Period() / 64.0)) {}

  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     PhaseState* phase_state, PropagationObserver* observer,
                     const CancellationToken* cancel) override;
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return failure_; }

 private:
  // Scans one arc that starts at tau0 with the given motion, up to s_max.
  template <typename Motion, typename Cuts>
  ArcEnd ScanArc(const Motion& motion, Region region, double tau0, double s_max,
                 const Cuts& next_cut, double time_origin, PropagationObserver* observer);

  // Next cut after s in free flight: the next zero of F, F' or F'' (see file comment).
  double NextFreeFlightCut(double theta0, double s, double s_max) const;

  Model model_;
  ContactConstants contact_;
  double period_;
  double contact_step_;
  SolverStatistics statistics_;
  std::string failure_;
};

// Phases at which F, F' and F'' vanish. F = F_m + F_p sin(theta) has zeros only when
// |F_m| <= F_p.
std::array<double, 6> CutPhases(const Model& m, int* count) {
  std::array<double, 6> phases{};
  int n = 0;
  phases[n++] = 0.0;                         // F'' = 0
  phases[n++] = std::numbers::pi;            // F'' = 0
  phases[n++] = 0.5 * std::numbers::pi;      // F' = 0
  phases[n++] = 1.5 * std::numbers::pi;      // F' = 0
  const double ratio = -m.mean_force_n / m.force_amplitude_n;
  if (std::abs(ratio) <= 1.0) {
    const double first = std::asin(ratio);
    phases[n++] = first;                     // F = 0
    phases[n++] = std::numbers::pi - first;  // F = 0
  }
  *count = n;
  return phases;
}

double ExactPropagator::NextFreeFlightCut(double theta0, double s, double s_max) const {
  int count = 0;
  const std::array<double, 6> phases = CutPhases(model_, &count);
  const double w = model_.omega_rad_s;
  double next = s_max;
  for (int i = 0; i < count; ++i) {
    // Time after the arc start at which the phase theta0 + w s' reaches phases[i]
    // (mod 2 pi), then the first such time after s.
    double offset = std::fmod(phases[i] - theta0, kTwoPi);
    if (offset < 0.0) offset += kTwoPi;
    double cut = offset / w;
    while (cut <= s) cut += period_;
    if (cut < next) next = cut;
  }
  return next;
}

Sample KinematicSample(const Model& model, double t, Region region, const Kinematics& k) {
  return MakeSample(model, t, region, k.x, k.v, k.a);
}

// Delivers the samples the observer wants inside the arc [tau0, tau0 + s_end).
template <typename Motion>
void EmitSamples(const Model& model, const Motion& motion, Region region, double tau0,
                 double s_end, double time_origin, PropagationObserver* observer) {
  for (;;) {
    const double t = observer->NextSampleTime();
    const double s = (t - time_origin) - tau0;
    if (!(s < s_end)) return;  // also ends on +inf
    observer->OnSample(KinematicSample(model, t, region, motion.At(s)));
  }
}

template <typename Motion, typename Cuts>
ArcEnd ExactPropagator::ScanArc(const Motion& motion, Region region, double tau0,
                                double s_max, const Cuts& next_cut, double time_origin,
                                PropagationObserver* observer) {
  const double b = model_.half_backlash_m;
  const int side = SideSign(region);
  const bool want_critical = observer != nullptr && observer->WantsCriticalPoints();
  auto tolerance = [&](double s) { return TimeTolerance(tau0 + s); };
  auto report = [&](CriticalKind kind, double s, const Kinematics& k, bool is_maximum = false) {
    // time_origin + (tau0 + s): the same sum that stamps the next arc's start.
    observer->OnCriticalPoint(kind, KinematicSample(model_, time_origin + (tau0 + s), region, k),
                              is_maximum);
  };
  // Interior zeros of v, a and jerk on [l, r] (at most one each on a cut piece).
  // A zero exactly on a cut (in free flight the jerk vanishes with F', a cut) belongs to
  // the piece it ends, unless that is the end of the arc, which is reported anyway.
  auto report_critical = [&](double l, const Kinematics& kl, double r, const Kinematics& kr,
                             bool r_is_interior) {
    auto scan = [&](CriticalKind kind, double Kinematics::*component,
                    double Kinematics::*slope) {
      const double fl = kl.*component;
      const double fr = kr.*component;
      if (fr == 0.0 && fl != 0.0 && r_is_interior) {
        report(kind, r, kr, /*is_maximum=*/fl > 0.0);
        return;
      }
      if (!(fl * fr < 0.0)) return;
      const double s = FindSignChangeWithSlope(
          [&](double t) {
            const Kinematics k = motion.At(t);
            return std::pair(k.*component, k.*slope);
          },
          l, r, fl, kl.*slope, tolerance(r));
      report(kind, s, motion.At(s), /*is_maximum=*/fl > 0.0);
    };
    scan(CriticalKind::kXExtremum, &Kinematics::v, &Kinematics::a);
    scan(CriticalKind::kVExtremum, &Kinematics::a, &Kinematics::jerk);
    scan(CriticalKind::kAExtremum, &Kinematics::jerk, &Kinematics::snap);
  };

  // x + offset and its slope v, for the crossings of x = -offset.
  auto offset_by = [&](double offset) {
    return [&motion, offset](double t) {
      const Kinematics k = motion.At(t);
      return std::pair(k.x + offset, k.v);
    };
  };
  // Looks for a switch on [l, r], on which x is monotone.
  auto find_switch = [&](double l, const Kinematics& kl, double r, const Kinematics& kr,
                         ArcEnd* end) -> bool {
    if (side == 0) {
      // The direction of the piece decides which boundary it can reach. A piece may start
      // *on* that boundary: after a grazing exit the motion dips into the gap by less
      // than rounding (x(turning point) == b) and comes straight back; the switch is then
      // at the piece's start, not never (a strict x < b test let it fly through the
      // tooth).
      const bool rising = kl.v + kr.v > 0.0;
      if (rising && kl.x <= b && kr.x >= b) {
        end->s = FindSignChangeWithSlope(offset_by(-b), l, r, kl.x - b, kl.v, tolerance(r));
        end->next_region = Region::kDrivingContact;
      } else if (!rising && kl.x >= -b && kr.x <= -b) {
        end->s = FindSignChangeWithSlope(offset_by(b), l, r, kl.x + b, kl.v, tolerance(r));
        end->next_region = Region::kDrivenContact;
      } else {
        return false;
      }
    } else {
      // Penetration g = side x - b >= 0 in contact; leaving when it turns negative.
      const double gl = side * kl.x - b;
      const double gr = side * kr.x - b;
      if (!(gl >= 0.0 && gr < 0.0)) return false;
      // Shifted so that the finder's "reached the sign of f(hi)" means g < 0.
      auto g = [&](double t) {
        const Kinematics k = motion.At(t);
        const double value = side * k.x - b;
        return std::pair(value < 0.0 ? value : std::max(value, std::numeric_limits<double>::min()),
                         side * k.v);
      };
      end->s = FindSignChangeWithSlope(g, l, r, std::max(gl, std::numeric_limits<double>::min()),
                                       side * kl.v, tolerance(r));
      end->next_region = Region::kFreeFlight;
    }
    end->switched = true;
    end->at_end = motion.At(end->s);
    return true;
  };

  Kinematics k_left = motion.At(0.0);
  if (want_critical) report(CriticalKind::kArcStart, 0.0, k_left);
  double left = 0.0;
  ArcEnd end;
  while (left < s_max) {
    {
      // Stride over stretches where provably nothing happens: no switch, and when
      // turning points are wanted, none of those either.
      const double horizon =
          want_critical ? motion.QuietHorizon(k_left) : motion.ContactHorizon(k_left);
      if (horizon > 0.0 && left + horizon > next_cut(left)) {
        left = std::min(left + horizon, s_max);
        k_left = motion.At(left);
        continue;
      }
    }
    double right = std::min(next_cut(left), s_max);
    Kinematics k_right = motion.At(right);
    if (side != 0) {
      // In contact the cuts alone do not make a piece simple: a bounce can leave and
      // return between two samples (v with two zeros inside), or a bracket can hold three
      // crossings. A function f cannot vanish on [l, r] if f(l) and f(r) share a sign and
      // min |f| exceeds h^2 / 8 max |f''| (f stays above its chord minus that). The piece
      // is halved until one of these holds: g has no zero (no switch at all), v has none
      // (g monotone: at most one crossing, seen as a sign change), or a has none (v
      // monotone: at most one turning point, where the search below splits).
      auto cannot_vanish = [](double fl, double fr, double h, double curvature) {
        return fl * fr > 0.0 && std::min(std::abs(fl), std::abs(fr)) > 0.125 * h * h * curvature;
      };
      for (int depth = 0; depth < kMaxContactSubdivisions; ++depth) {
        const double h = right - left;
        if (cannot_vanish(side * k_left.x - b, side * k_right.x - b, h,
                          motion.DerivativeBound(2, k_left)) ||
            cannot_vanish(k_left.v, k_right.v, h, motion.DerivativeBound(3, k_left)) ||
            cannot_vanish(k_left.a, k_right.a, h, motion.DerivativeBound(4, k_left))) {
          break;
        }
        right = left + 0.5 * h;
        k_right = motion.At(right);
      }
    }
    // Split at the turning point so that x is monotone on each sub-piece.
    double split = right;
    Kinematics k_split = k_right;
    if (k_left.v * k_right.v < 0.0) {
      split = FindSignChangeWithSlope(
          [&](double t) {
            const Kinematics k = motion.At(t);
            return std::pair(k.v, k.a);
          },
          left, right, k_left.v, k_left.a, tolerance(right));
      k_split = motion.At(split);
    }
    if (find_switch(left, k_left, split, k_split, &end) ||
        (split < right && find_switch(split, k_split, right, k_right, &end))) {
      if (want_critical) {
        report_critical(left, k_left, end.s, end.at_end, /*r_is_interior=*/false);
        report(CriticalKind::kArcEnd, end.s, end.at_end);
      }
      return end;
    }
    if (want_critical) report_critical(left, k_left, right, k_right, right < s_max);
    left = right;
    k_left = k_right;
  }
  end.s = s_max;
  end.switched = false;
  end.next_region = region;
  end.at_end = k_left;
  if (want_critical) report(CriticalKind::kArcEnd, s_max, k_left);
  return end;
}

RunOutcome ExactPropagator::Advance(std::int64_t period_index, double tau_begin,
                                    double tau_end, PhaseState* phase_state,
                                    PropagationObserver* observer,
                                    const CancellationToken* cancel) {
  const double time_origin = static_cast<double>(period_index) * period_;
  const double w = model_.omega_rad_s;
  double tau = tau_begin;
  int arcs_without_progress = 0;
  while (tau < tau_end) {
    if (IsCancelled(cancel)) return RunOutcome::kCancelled;
    const double s_max = tau_end - tau;
    const double theta0 = w * tau + model_.phase_rad;
    const Region region = phase_state->region;
    const State start = phase_state->state;

    ArcEnd end;
    if (region == Region::kFreeFlight) {
      const FreeFlightMotion motion(model_, theta0, start.x_m, start.v_m_s);
      auto cuts = [&](double s) { return NextFreeFlightCut(theta0, s, s_max); };
      end = ScanArc(motion, region, tau, s_max, cuts, time_origin, observer);
      if (observer != nullptr) EmitSamples(model_, motion, region, tau, end.s, time_origin, observer);
    } else {
      const ContactMotion motion(model_, contact_, SideSign(region), theta0, start.x_m,
                                 start.v_m_s);
      auto cuts = [&](double s) { return s + contact_step_; };
      end = ScanArc(motion, region, tau, s_max, cuts, time_origin, observer);
      if (observer != nullptr) EmitSamples(model_, motion, region, tau, end.s, time_origin, observer);
    }
    ++statistics_.segments;

    const double tau_next = end.switched ? tau + end.s : tau_end;
    if (observer != nullptr) observer->OnArc(region, time_origin + tau, time_origin + tau_next);
    arcs_without_progress = (tau_next > tau) ? 0 : arcs_without_progress + 1;
    if (arcs_without_progress > kMaxArcsWithoutProgress) {
      failure_ = "region switching made no progress at t = " +
                 std::to_string(time_origin + tau) + " s";
      return RunOutcome::kSolverFailure;
    }
    tau = std::min(tau_next, tau_end);

    phase_state->state.v_m_s = end.at_end.v;
    if (end.switched) {
      // Snap to the boundary crossed: the root is within a few ulps of it.
      const int new_side = SideSign(end.next_region);
      const int crossed_side = new_side != 0 ? new_side : SideSign(region);
      phase_state->state.x_m = crossed_side * model_.half_backlash_m;
      phase_state->region = end.next_region;
      if (observer != nullptr) {
        ContactEvent event;
        event.t_s = time_origin + tau;
        event.side = crossed_side > 0 ? ContactSide::kDriving : ContactSide::kDriven;
        event.transition =
            new_side != 0 ? ContactTransition::kEnter : ContactTransition::kLeave;
        event.v_m_s = end.at_end.v;
        observer->OnContactEvent(event);
      }
    } else {
      phase_state->state.x_m = end.at_end.x;
    }
  }
  return RunOutcome::kCompleted;
}

}  // namespace

std::unique_ptr<Propagator> MakeExactPropagator(const Model& model) {
  return std::make_unique<ExactPropagator>(model);
}

}  // namespace gearrattle::core::internal
