// The piecewise-exact solver: closed forms in each region (free_flight_motion.h,
// contact_motion.h); the only numerics is locating the region switches and turning
// points, to a few ulps in time, by bracketing and a safeguarded root finder
// (arc_scanner.h).
//
// The scanner needs pieces on which v has at most one zero. In free flight the cuts are
// rigorous: v' = -(c_f/m) v + F/m, so at each zero of v the sign of v' is that of F and
// all zeros of v between two zeros of F cross the same way: there is at most one. The
// same argument with F' and F'' bounds the zeros of a and of the jerk, so the cuts are
// the zeros of F, F' and F'' (known in closed form for the paper's single harmonic,
// isolated with certified bounds for engine-order harmonics: force_cuts.h). In contact
// the motion is a damped
// oscillation at w_d riding on the slow forced response; the cuts are spaced
// pi / (8 w_d), an eighth of the time between successive turning points of the
// oscillation, and the scanner halves a piece until a chord bound proves it simple.
//
// A rectangular-wave mesh stiffness (mesh_schedule.h) ends contact arcs at its switches:
// the state carries over, the next arc is the closed form with the other stiffness, and
// the monodromy gets that arc's own transition and no saltation (the vector field jumps
// in time only, not across a surface in the state space).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "arc_scanner.h"
#include "gearrattle/solver_options.h"
#include "contact_motion.h"
#include "force_cuts.h"
#include "free_flight_motion.h"
#include "mesh_schedule.h"
#include "propagator.h"
#include "tangent.h"

namespace gearrattle::core::internal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Guard against a switching loop that makes no progress in time (it would mean a bug
// or a degenerate input, never a physical motion: contact phases last ~pi / w_d).
constexpr int kMaxArcsWithoutProgress = 64;

Sample KinematicSample(const Model& model, double t, Region region, const Kinematics& k) {
  return MakeSample(model, t, region, k.x, k.v, k.a);
}

// Delivers the samples the observer wants inside the arc [tau0, tau0 + s_end), each
// evaluated by `at` (s -> Kinematics); returns how many.
template <typename At>
std::int64_t EmitSamples(const Model& model, At&& at, Region region, double tau0, double s_end,
                         double time_origin, PropagationObserver* observer) {
  for (std::int64_t emitted = 0;; ++emitted) {
    const double t = observer->NextSampleTime();
    const double s = (t - time_origin) - tau0;
    if (!(s < s_end)) return emitted;  // also ends on +inf
    observer->OnSample(KinematicSample(model, t, region, at(s)));
  }
}

// In contact the samples walk (ContactSampleWalk: equally spaced samples by rotations of
// the phasors) instead of evaluating the closed form. Free flight keeps At: its periodic
// part alone is F_p / (m w^2), metres at 20 Hz against b = 50 um, so a walk on it (tried)
// rounded to 2e-11 b where At's increments keep 1e-15; and free flights are short.
void EmitArcSamples(const Model& model, const CountedMotion<FreeFlightMotion>& motion, Region region,
                    double tau0, double s_end, double time_origin, PropagationObserver* observer,
                    std::int64_t* /*walked*/) {
  EmitSamples(model, [&](double s) { return motion.At(s); }, region, tau0, s_end, time_origin, observer);
}
void EmitArcSamples(const Model& model, const CountedMotion<ContactMotion>& motion, Region region,
                    double tau0, double s_end, double time_origin, PropagationObserver* observer,
                    std::int64_t* walked) {
  ContactSampleWalk walk(motion.motion());
  *walked += EmitSamples(model, [&](double s) { return walk.At(s); }, region, tau0, s_end,
                         time_origin, observer);
}

class ExactPropagator final : public Propagator {
 public:
  explicit ExactPropagator(const Model& model)
      : model_(model),
        contact_(model),
        schedule_(model),
        single_pair_(model, model.mesh ? model.mesh->single_pair_n_per_m : model.stiffness_n_per_m),
        double_pair_(model, model.mesh ? model.mesh->double_pair_n_per_m : model.stiffness_n_per_m),
        period_(model.Period()),
        forcing_period_(2.0 * std::numbers::pi / model.omega_rad_s),
        contact_step_(std::min(
            std::numbers::pi / (8.0 * std::max({contact_.damped_frequency,
                                                single_pair_.damped_frequency,
                                                double_pair_.damped_frequency})),
            model.Period() / (64.0 * model.HighestOrder()))),
        free_flight_decay_rate_(-model.DampingIn(Region::kFreeFlight) / model.mass_kg),
        quadrature_piece_(QuadraturePiece(model)),
        free_flight_quadrature_piece_(FreeFlightQuadraturePiece(model)) {
    RequireSolverSupports(model, SolverOptions{});  // the smooth wave has no closed form
    statistics_.evaluations = 0;
    statistics_.root_searches = 0;
    statistics_.walked_samples = 0;
    if (!model.harmonics.empty()) harmonic_cuts_ = ForceSignChanges(model);
  }

  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     PhaseState* phase_state, PropagationObserver* observer,
                     const CancellationToken* cancel) override;
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return failure_; }

 private:
  // Scans one arc that starts at tau0 with the given motion, up to s_max, and delivers
  // the samples the observer wants inside it.
  template <typename RawMotion, typename Cuts>
  ArcEnd ScanArc(const RawMotion& raw_motion, Region region, double tau0, double s_max,
                 const Cuts& next_cut, double time_origin, PropagationObserver* observer) {
    using Motion = CountedMotion<RawMotion>;
    const Motion motion(raw_motion, &statistics_.evaluations);
    // Contact arcs put off the critical points of an observer that wants only some of them
    // until the end of the period (SearchDeferredCriticalPoints); free flight has no
    // bounds to prune them with (FreeFlightMotion::DerivativeBound).
    constexpr bool kDefers = std::is_same_v<RawMotion, ContactMotion>;
    const std::size_t deferred_before = deferred_.size();
    ArcEnd end = ArcScanner<Motion, Cuts>(model_, motion, region, tau0, s_max, next_cut,
                                          time_origin, observer, &statistics_.root_searches,
                                          kDefers ? &deferred_ : nullptr)
                     .Scan();
    if constexpr (kDefers) {
      if (deferred_.size() > deferred_before) {
        deferred_arcs_.push_back(
            {raw_motion, region, tau0, s_max, time_origin, deferred_before, deferred_.size()});
      }
    }
    if (observer != nullptr) {
      EmitArcSamples(model_, motion, region, tau0, end.s, time_origin, observer,
                     &statistics_.walked_samples);
      if (observer->WantsPower()) ReportPower(motion, region, tau0, end, observer);
      if (observer->WantsQuadrature()) {
        ForEachQuadratureNode(0.0, end.s, quadrature_piece_, [&](double s, double weight) {
          const Kinematics k = motion.At(s);
          observer->OnQuadratureNode(region, tau0 + s, weight, k.x, k.v);
        });
      }
    }
    return end;
  }
  // The arc's power integrals (PropagationObserver::WantsPower): closed forms in contact.
  void ReportPower(const CountedMotion<ContactMotion>& motion, Region region, double /*tau0*/,
                   const ArcEnd& end, PropagationObserver* observer) const {
    const ArcPowerIntegrals integrals = motion.motion().PowerIntegrals(end.s, end.at_end.x);
    observer->OnPower(integrals.force_velocity,
                      model_.DampingIn(region) * integrals.velocity_squared);
  }
  // In free flight: undamped, m x'' = F, so F x' = d/dt (m x'^2 / 2) and the work is the
  // kinetic energy gained; damped, the rule of FreeFlightQuadraturePiece (a few pieces:
  // free flights are short against its time scales).
  void ReportPower(const CountedMotion<FreeFlightMotion>& motion, Region region, double tau0,
                   const ArcEnd& end, PropagationObserver* observer) const {
    const double damping = model_.DampingIn(region);
    if (damping == 0.0) {
      const double v0 = motion.motion().initial_velocity();
      const double v1 = end.at_end.v;
      observer->OnPower(0.5 * model_.mass_kg * (v1 - v0) * (v1 + v0), 0.0);
      return;
    }
    double input = 0.0, dissipated = 0.0;
    ForEachQuadratureNode(0.0, end.s, free_flight_quadrature_piece_, [&](double s, double weight) {
      const double v = motion.At(s).v;
      input += weight * model_.Force(tau0 + s) * v;
      dissipated += weight * damping * v * v;
    });
    observer->OnPower(input, dissipated);
  }
  // The closed-form state-transition matrix of an arc of `duration` in `region`.
  void ReportTransition(Region region, const ContactConstants& contact, double duration,
                        PropagationObserver* observer) const {
    observer->OnArcTransition(region == Region::kFreeFlight
                                  ? FreeFlightTransition(free_flight_decay_rate_, duration)
                                  : ContactTransition(contact, duration));
  }
  // The contact solution's constants in force on `side` from tau on.
  const ContactConstants& ContactAt(int side, double tau) const {
    if (!schedule_.active()) return contact_;
    return schedule_.LevelAt(side, tau) == model_.mesh->double_pair_n_per_m ? double_pair_
                                                                           : single_pair_;
  }
  // Moves the phase state to the end of the arc and reports the switch, if any.
  void FinishArc(const ArcEnd& end, Region region, double t_switch, PhaseState* phase_state,
                 PropagationObserver* observer) const;

  // Next cut after s in free flight: the next zero of F, F' or F'' (see file comment).
  double NextFreeFlightCut(double theta0, double tau0, double s, double s_max) const;
  // The same from the precomputed sign changes of a multi-harmonic force.
  double NextHarmonicCut(double tau0, double s, double s_max) const;

  Model model_;
  ContactConstants contact_;
  MeshSchedule schedule_;
  ContactConstants single_pair_, double_pair_;  // K1 and K2 (contact_'s without a wave)
  double period_;
  double forcing_period_;  // 2 pi / w: the single harmonic's cuts repeat with it
  double contact_step_;
  double free_flight_decay_rate_;  // -c_f / m
  double quadrature_piece_;
  double free_flight_quadrature_piece_;
  std::vector<double> harmonic_cuts_;  // sign changes of F, F', F'' in [0, T) (harmonics)
  // The contact arcs of the period being advanced whose scans deferred searches, with
  // the items of deferred_ that are theirs.
  struct DeferredArc {
    ContactMotion motion;
    Region region;
    double tau0, s_max, time_origin;
    std::size_t begin, end;
  };
  // Runs the searches the period's contact arcs deferred, now that the observer has seen
  // every sample, arc end and free flight of the period.
  void SearchDeferredCriticalPoints(PropagationObserver* observer);

  SolverStatistics statistics_;
  std::string failure_;
  std::vector<DeferredCritical> deferred_;  // reused from period to period
  std::vector<DeferredArc> deferred_arcs_;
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

void ExactPropagator::SearchDeferredCriticalPoints(PropagationObserver* observer) {
  auto cuts = [this](double s) { return s + contact_step_; };  // the contact arcs' cuts
  for (const DeferredArc& arc : deferred_arcs_) {
    using Motion = CountedMotion<ContactMotion>;
    const Motion motion(arc.motion, &statistics_.evaluations);
    ArcScanner<Motion, decltype(cuts)>(model_, motion, arc.region, arc.tau0, arc.s_max, cuts,
                                       arc.time_origin, observer, &statistics_.root_searches,
                                       nullptr)
        .SearchDeferred(std::span(deferred_).subspan(arc.begin, arc.end - arc.begin));
  }
  deferred_.clear();
  deferred_arcs_.clear();
}

double ExactPropagator::NextHarmonicCut(double tau0, double s, double s_max) const {
  const double tau = tau0 + s;
  auto next = std::upper_bound(harmonic_cuts_.begin(), harmonic_cuts_.end(), tau);
  const double cut = next != harmonic_cuts_.end() ? *next
                     : harmonic_cuts_.empty()     ? tau + period_
                                                  : harmonic_cuts_.front() + period_;
  return std::min(std::max(cut - tau0, std::nextafter(s, s_max)), s_max);
}

double ExactPropagator::NextFreeFlightCut(double theta0, double tau0, double s,
                                          double s_max) const {
  if (!model_.harmonics.empty()) return NextHarmonicCut(tau0, s, s_max);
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
    while (cut <= s) cut += forcing_period_;
    if (cut < next) next = cut;
  }
  return next;
}

RunOutcome ExactPropagator::Advance(std::int64_t period_index, double tau_begin,
                                    double tau_end, PhaseState* phase_state,
                                    PropagationObserver* observer,
                                    const CancellationToken* cancel) {
  const double time_origin = static_cast<double>(period_index) * period_;
  const double w = model_.omega_rad_s;
  double tau = tau_begin;
  deferred_.clear();
  deferred_arcs_.clear();
  int arcs_without_progress = 0;
  while (tau < tau_end) {
    if (IsCancelled(cancel)) return RunOutcome::kCancelled;
    const double theta0 = w * tau + model_.phase_rad;
    const Region region = phase_state->region;
    const State start = phase_state->state;
    const int side = SideSign(region);
    // A contact arc ends at the next stiffness switch at the latest.
    const double arc_limit =
        side != 0 && schedule_.active() ? std::min(tau_end, schedule_.NextSwitch(side, tau)) : tau_end;
    const double s_max = arc_limit - tau;
    const ContactConstants& contact = ContactAt(side, tau);

    ArcEnd end;
    if (region == Region::kFreeFlight) {
      const FreeFlightMotion motion(model_, theta0, start.x_m, start.v_m_s, tau);
      auto cuts = [&](double s) { return NextFreeFlightCut(theta0, tau, s, s_max); };
      end = ScanArc(motion, region, tau, s_max, cuts, time_origin, observer);
    } else {
      const ContactMotion motion(model_, contact, side, theta0, start.x_m, start.v_m_s, tau);
      auto cuts = [&](double s) { return s + contact_step_; };
      end = ScanArc(motion, region, tau, s_max, cuts, time_origin, observer);
    }
    ++statistics_.segments;

    const double tau_next = end.switched ? tau + end.s : arc_limit;
    if (observer != nullptr) {
      observer->OnArc(region, time_origin + tau, time_origin + tau_next);
      if (observer->WantsTangent()) {
        ReportTransition(region, contact, end.switched ? end.s : s_max, observer);
      }
    }
    arcs_without_progress = (tau_next > tau) ? 0 : arcs_without_progress + 1;
    if (arcs_without_progress > kMaxArcsWithoutProgress) {
      failure_ = "region switching made no progress at t = " +
                 std::to_string(time_origin + tau) + " s";
      return RunOutcome::kSolverFailure;
    }
    tau = std::min(tau_next, tau_end);
    FinishArc(end, region, time_origin + tau, phase_state, observer);
  }
  if (!deferred_arcs_.empty()) SearchDeferredCriticalPoints(observer);
  return RunOutcome::kCompleted;
}

void ExactPropagator::FinishArc(const ArcEnd& end, Region region, double t_switch,
                                PhaseState* phase_state, PropagationObserver* observer) const {
  phase_state->state.v_m_s = end.at_end.v;
  if (!end.switched) {
    phase_state->state.x_m = end.at_end.x;
    return;
  }
  // Snap to the boundary crossed: the root is within a few ulps of it.
  const int new_side = SideSign(end.next_region);
  const int crossed_side = new_side != 0 ? new_side : SideSign(region);
  phase_state->state.x_m = crossed_side * model_.half_backlash_m;
  phase_state->region = end.next_region;
  if (observer == nullptr) return;
  if (observer->WantsTangent()) {
    observer->OnSaltation(DampingSaltation(model_.DampingIn(region),
                                           model_.DampingIn(end.next_region), model_.mass_kg));
  }
  ContactEvent event;
  event.t_s = t_switch;
  event.side = crossed_side > 0 ? ContactSide::kDriving : ContactSide::kDriven;
  event.transition = new_side != 0 ? ContactTransition::kEnter : ContactTransition::kLeave;
  event.v_m_s = end.at_end.v;
  observer->OnContactEvent(event);
}

}  // namespace

std::unique_ptr<Propagator> MakeExactPropagator(const Model& model) {
  return std::make_unique<ExactPropagator>(model);
}

}  // namespace gearrattle::core::internal
