// Internal: the interface both solvers implement. A propagator advances the motion
// through one stretch of one forcing period (time kept inside the period, tau in
// [0, T]) and reports what happened to an observer; simulate, steady state and sweeps
// are written once on top of it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/trajectory.h"
#include "matrix2.h"

namespace gearrattle::core::internal {

// The motion's state plus the region it is in: at x = +-b the region depends on the
// direction of travel, so it cannot be recovered from x alone.
struct PhaseState {
  State state;
  Region region = Region::kFreeFlight;
};

// Region of an initial state at phase theta: interior points are unambiguous; on a
// boundary the direction of travel decides, and at rest the force.
Region InitialRegion(const Model& model, const State& state, double theta);

enum class CriticalKind {
  kArcStart,    // one-sided limit at the start of an arc (after a switch)
  kArcEnd,      // one-sided limit at the end of an arc (before a switch)
  kXExtremum,   // v = 0 inside an arc
  kVExtremum,   // a = 0 inside an arc
  kAExtremum,   // jerk = 0 inside an arc
};

// Bounds on x, v and a over a stretch of one arc: closed intervals, infinite where
// nothing better is known, never NaN.
struct ValueRange {
  double lo, hi;
};
struct MotionRanges {
  ValueRange x, v, a;
  // The stretch may hold a turning point of x (the only critical points that bear on the
  // grazing margin).
  bool x_turning_point = true;
};

// [lo, hi] widened by far more than the rounding of the bounds that made it (1e-12 of
// its size), to infinity when those overflowed or were undefined.
inline ValueRange PaddedRange(double lo, double hi) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!(std::isfinite(lo) && std::isfinite(hi))) return {-kInfinity, kInfinity};
  const double pad = 1e-12 * std::max(std::abs(lo), std::abs(hi)) +
                     std::numeric_limits<double>::min();
  return {lo - pad, hi + pad};
}

// The range of f on [l, r] from its ends and a bound on |f''| there: f stays within
// h^2 / 8 of that bound of its chord. Unbounded where the bound is infinite or NaN.
inline ValueRange ChordRange(double f_l, double f_r, double h, double curvature) {
  const double sag = 0.125 * h * h * curvature;
  return PaddedRange(std::min(f_l, f_r) - sag, std::max(f_l, f_r) + sag);
}

class PropagationObserver {
 public:
  virtual ~PropagationObserver() = default;
  // Absolute time of the next sample wanted, +inf for none. Samples are delivered in
  // order; after OnSample the observer advances to its next time.
  virtual double NextSampleTime() const { return std::numeric_limits<double>::infinity(); }
  virtual void OnSample(const Sample& /*sample*/) {}
  virtual void OnContactEvent(const ContactEvent& /*event*/) {}
  // Every arc [t_begin, t_end] spent in one region, in order.
  virtual void OnArc(Region /*region*/, double /*t_begin*/, double /*t_end*/) {}
  // Candidates for extrema of x, v, a and the mesh forces; only requested when
  // WantsCriticalPoints() (the search costs extra evaluations). For the interior
  // extrema, is_maximum tells a maximum (the derivative falls through zero) from a
  // minimum; it means nothing for arc ends.
  virtual bool WantsCriticalPoints() const { return false; }
  virtual void OnCriticalPoint(CriticalKind /*kind*/, const Sample& /*sample*/,
                               bool /*is_maximum*/) {}
  // False when the observer keeps only some critical points: then the propagator asks
  // CriticalPointsCouldMatter before it searches.
  virtual bool WantsEveryCriticalPoint() const { return true; }
  // Asked before interior critical points are searched on a stretch of an arc in
  // `region` over which x, v and a provably stay within `ranges`: false when nothing
  // there can change what the observer keeps, so that the search may be skipped.
  virtual bool CriticalPointsCouldMatter(Region /*region*/, const MotionRanges& /*ranges*/) const {
    return true;
  }
  // The tangent dynamics, only when WantsTangent(): after each OnArc, the state-transition
  // matrix of that arc (d state(end) / d state(start) along it); then, when the arc ended
  // in a switch, the saltation matrix of the switch. Their product over a stretch is the
  // Jacobian of the map from its start state to its end state.
  virtual bool WantsTangent() const { return false; }
  virtual void OnArcTransition(const ScaledMatrix2& /*transition*/) {}
  virtual void OnSaltation(const Matrix2& /*saltation*/) {}
  // The power integrals of each arc, only when WantsPower(): after each OnArc (exact) or
  // each integrator step (CVODE), int F x' dt and int c x'^2 dt over what was just
  // advanced (J). The exact solver integrates them in closed form on contact arcs and
  // undamped free flight (the kinetic energy gained), and by the rule below on damped free
  // flight; CVODE by the rule below on its dense output.
  virtual bool WantsPower() const { return false; }
  virtual void OnPower(double /*input_work_j*/, double /*dissipated_j*/) {}
  // Quadrature of integrals over the motion, only when WantsQuadrature(): the nodes and
  // weights of a Gauss-Legendre rule on pieces of every arc (kQuadrature below), with the
  // state there; tau is the time inside the forcing period. Sum w f(tau, x, v) over them
  // is the integral of f over the stretch advanced, to round-off for smooth f.
  virtual bool WantsQuadrature() const { return false; }
  virtual void OnQuadratureNode(Region /*region*/, double /*tau*/, double /*weight*/,
                                double /*x*/, double /*v*/) {}
};

// The Gauss-Legendre rule the propagators apply on each piece of an arc: pieces no longer
// than 1 / kQuadraturePiecesPerRadian rad of the fastest oscillation there (the forcing's
// highest harmonic, the contact's w_d), so that the 8-point rule (exact for polynomials
// of degree 15) integrates the arcs' exponentials and sinusoids to round-off: on 2 rad
// of a sinusoid its error bound, 2^17 (8!)^4 / (17 (16!)^3), is ~2e-18 relative. The
// pieces were 1/2 rad until issue 16 measured that their nodes were 77-93 % of the exact
// solver's closed-form evaluations; 2 rad left the energy balances at round-off.
struct GaussLegendre8 {
  static constexpr int kNodes = 8;
  static constexpr double kNode[kNodes] = {
      -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
      0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static constexpr double kWeight[kNodes] = {
      0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
      0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
};
inline constexpr double kQuadraturePiecesPerRadian = 0.5;  // pieces of at most 2 rad

// Calls eval(tau, weight) at the rule's nodes over [tau_begin, tau_end], in pieces of at
// most max_piece.
template <typename Eval>
void ForEachQuadratureNode(double tau_begin, double tau_end, double max_piece, Eval&& eval) {
  const double span = tau_end - tau_begin;
  if (!(span > 0.0)) return;
  const int pieces = std::max(1, static_cast<int>(std::ceil(span / max_piece)));
  const double h = span / pieces;
  for (int p = 0; p < pieces; ++p) {
    const double mid = tau_begin + (p + 0.5) * h;
    for (int i = 0; i < GaussLegendre8::kNodes; ++i) {
      eval(mid + 0.5 * h * GaussLegendre8::kNode[i], 0.5 * h * GaussLegendre8::kWeight[i]);
    }
  }
}

// The longest quadrature piece for a model: 2 rad of its fastest oscillation.
double QuadraturePiece(const Model& model);
// The same in free flight, where the motion's fastest time scales are the forcing's
// highest harmonic and the decay rate c_f / m of the free-flight damping (no w_d).
double FreeFlightQuadraturePiece(const Model& model);

class Propagator {
 public:
  virtual ~Propagator() = default;
  // Advances from tau_begin to tau_end (0 <= tau_begin < tau_end <= T) of forcing period
  // `period_index` (absolute time t = period_index T + tau). Cancellation is polled
  // between arcs and steps.
  virtual RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                             PhaseState* phase_state, PropagationObserver* observer,
                             const CancellationToken* cancel) = 0;
  virtual const SolverStatistics& statistics() const = 0;
  virtual std::string failure_message() const { return {}; }
};

std::unique_ptr<Propagator> MakeExactPropagator(const Model& model);
std::unique_ptr<Propagator> MakeCvodePropagator(const Model& model, const CvodeOptions& options);
std::unique_ptr<Propagator> MakePropagator(const Model& model, const SolverOptions& options);

// A sample from a bare state, its acceleration from the equation of motion (used only
// for the closing sample of a run: inside arcs the closed forms give it directly).
// tau is the time inside the forcing period, t the time reported.
Sample SampleFromState(const Model& model, double t, double tau, const PhaseState& phase_state);

// Builds a full sample (forces, region) from a kinematic state.
Sample MakeSample(const Model& model, double t, Region region, double x, double v, double a);

}  // namespace gearrattle::core::internal
