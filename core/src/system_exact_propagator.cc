// The exact system engine (docs/systems.md): closed-form arcs (system_arc.h), and between
// them the switches of the clearance elements, located on the gap functions by certified
// bracketing.
//
// In a region every watched function phi = sign (w_e . q - stop) is >= 0 (the element
// stays as it is while phi >= 0): between the stops u - g and g - l, in contact g - u or
// l - g. The arc is walked in pieces no longer than 1.2 / (its fastest rate), and on each
// piece each phi is shown either to stay positive (it cannot fall below the minimum of
// its cubic Hermite interpolant minus h^4 max|phi''''| / 384), or to be monotone (the
// same test on phi'), when a crossing is a sign change; otherwise the zero of phi' is
// located first if phi'' keeps its sign, or the piece is halved. A turning point of phi
// that just reaches zero (a grazing contact) thus shows as a sign change on one side of
// the split.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bracketed_root.h"
#include "propagator.h"
#include "system_arc.h"
#include "system_propagator.h"

namespace gearrattle::core::internal {
namespace {

constexpr int kMaxArcsWithoutProgress = 64;
// Halvings of a piece whose bounds cannot yet decide (2^-30 of a piece: far below any
// contact phase of the motion).
constexpr int kMaxSubdivisions = 30;
// Pieces of at most this many radians of the region's fastest rate. With the Hermite
// tests below, 1.0 to 1.4 took the fewest evaluations on the idler train (1,532 to 1,563
// against 1,782 at 0.6 and 1,774 at 1.8: longer pieces hold more turning points, each
// located before the piece is split).
constexpr double kPieceRadians = 1.2;

bool CannotVanish(double left, double right, double h, double curvature) {
  return left * right > 0.0 && std::min(std::abs(left), std::abs(right)) > 0.125 * h * h * curvature;
}

// Whether f > 0 on a piece of length h, from f and f' at both ends (both f > 0) and a
// bound on |f''''| over it: f is within h^4 max|f''''| / 384 of the cubic Hermite
// interpolant of those four values, so f > 0 where the cubic's minimum over the piece
// exceeds that. For a piece of rho radians of the fastest rate this margin is
// rho^2 / 48 of the chord test's (h^2 max|f''| / 8 below the smaller end), which lets
// the scan take pieces several times longer.
//
// `rounding`: the absolute rounding of the f values (a few ulps of the sums they are
// computed from), added to the margin so that a value a rounding above zero proves nothing.
bool StaysPositive(double f0, double d0, double f1, double d1, double h, double fourth,
                   double rounding) {
  if (!(f0 > 0.0 && f1 > 0.0)) return false;
  const double margin = h * h * h * h * fourth / 384.0 + rounding;
  if (std::min(f0, f1) <= margin) return false;
  // p(t) = f0 + b t + c t^2 + d t^3 on t in [0, 1]; its interior minima where p' = 0.
  const double b = h * d0;
  const double c = 3.0 * (f1 - f0) - 2.0 * h * d0 - h * d1;
  const double d = 2.0 * (f0 - f1) + h * d0 + h * d1;
  double minimum = std::min(f0, f1);
  auto consider = [&](double t) {
    if (t > 0.0 && t < 1.0) minimum = std::min(minimum, f0 + t * (b + t * (c + t * d)));
  };
  // 3 d t^2 + 2 c t + b = 0.
  const double qa = 3.0 * d, qb = 2.0 * c, qc = b;
  if (qa == 0.0) {
    if (qb != 0.0) consider(-qc / qb);
  } else {
    const double discriminant = qb * qb - 4.0 * qa * qc;
    if (discriminant >= 0.0) {
      const double root = std::sqrt(discriminant);
      // The stable pair of roots (no cancellation in -qb +- root).
      const double q = -0.5 * (qb + std::copysign(root, qb));
      if (q != 0.0) {
        consider(q / qa);
        consider(qc / q);
      } else {
        consider(0.0);
      }
    }
  }
  return minimum > margin;
}

// The same for a function of either sign: whether it keeps the sign of its ends.
bool KeepsSign(double f0, double d0, double f1, double d1, double h, double fourth,
               double rounding) {
  return f0 < 0.0 ? StaysPositive(-f0, -d0, -f1, -d1, h, fourth, rounding)
                  : StaysPositive(f0, d0, f1, d1, h, fourth, rounding);
}

// A bound on the rounding of values computed as sums of terms of these sizes: 64 ulps.
double RoundingOf(std::initializer_list<double> sizes) {
  double sum = 0.0;
  for (const double size : sizes) sum += std::abs(size);
  return 64.0 * std::numeric_limits<double>::epsilon() * sum;
}

// Whether f, of slope `slope` at a piece's left end and |f''| <= bound2 on it, stays
// within `rounding` of its left value across the piece of length h: then no subdivision
// can tell more of its sign than the arithmetic does, and the piece is as resolved as it
// can be. Without this test a touch within rounding of a stop (or a coordinate at rest)
// is halved on both sides down to the depth limit: 2^30 evaluations, a hang.
// The bound is asked for only when the slope alone leaves the piece within rounding,
// which almost no piece is: the scan's pieces pay one comparison for the test.
template <class Bound2>
bool BelowResolution(double slope, double h, const Bound2& bound2, double rounding) {
  if (h * std::abs(slope) > rounding) return false;
  return h * (std::abs(slope) + 0.5 * h * bound2()) <= rounding;
}

// One function the arc must watch: phi = sign (g_e - stop) >= 0 while element e stays.
struct Watched {
  int element = 0;
  ElementState after = ElementState::kFree;  // its state once phi < 0
  double sign = 1.0;
  double stop = 0.0;
  ArcFunctional functional;
};

class SystemExactPropagator final : public SystemPropagator {
 public:
  explicit SystemExactPropagator(const SystemModel& model)
      : dynamics_(model), crossing_points_(kMaxSubdivisions + 1),
        turning_points_(kMaxSubdivisions + 1) {
    statistics_.evaluations = 0;
    statistics_.root_searches = 0;
  }

  RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                     SystemPhaseState* state, SystemObserver* observer,
                     const CancellationToken* cancel) override;
  const SolverStatistics& statistics() const override { return statistics_; }
  std::string failure_message() const override { return failure_; }
  const SystemDynamics& dynamics() const override { return dynamics_; }

 private:
  struct Crossing {
    double s = std::numeric_limits<double>::infinity();
    std::vector<int> watched;  // those that cross at s (within the root tolerance)
  };

  // The point at s into `p`, one of the scratch points below (an evaluation then
  // allocates nothing once they have the arc's sizes).
  const ArcPoint& At(const SystemArc& arc, double s, ArcPoint* p) {
    ++statistics_.evaluations;
    arc.At(s, p);
    return *p;
  }
  // The point at s of this arc: one already evaluated (a root search's last two
  // iterates, the scan's ends, the point where the turning-point search stopped) when
  // one is at s, so that a search's root is not evaluated again, else evaluated into
  // `scratch`.
  const ArcPoint& PointAt(const SystemArc& arc, double s, ArcPoint* scratch) {
    for (const ArcPoint* known : {&root_points_[0], &root_points_[1], &scan_end_, &scan_left_,
                                  &scan_right_}) {
      if (known->s == s) return *known;
    }
    return At(arc, s, scratch);
  }
  // The same into `dest`, which must persist (a known point is copied).
  void PointInto(const SystemArc& arc, double s, ArcPoint* dest) {
    if (const ArcPoint& known = PointAt(arc, s, dest); &known != dest) *dest = known;
  }
  // Marks the points of the last arc unknown (no time is NaN).
  void ForgetPoints() {
    for (ArcPoint* p : {&root_points_[0], &root_points_[1], &scan_end_, &scan_left_, &scan_right_}) {
      p->s = std::numeric_limits<double>::quiet_NaN();
    }
  }
  void WatchedFunctions(const SystemArc& arc, RegionKey key, std::vector<Watched>* watched) const;
  const RegionArcConstants& Constants(RegionKey key, const RegionDecomposition& region) {
    std::unique_ptr<RegionArcConstants>& c = constants_[key];
    if (!c) c = std::make_unique<RegionArcConstants>(dynamics_, region);
    return *c;
  }
  double Phi(const SystemArc& arc, const Watched& w, const ArcPoint& p, int n) const {
    return w.sign * arc.Value(w.functional, p, n) - (n == 0 ? w.sign * w.stop : 0.0);
  }
  // The first crossing of `w` in [left, right], if any.
  std::optional<double> CrossingIn(const SystemArc& arc, const Watched& w, const ArcPoint& left,
                                   const ArcPoint& right, int depth);
  double LocateZero(const SystemArc& arc, const ArcFunctional& f, double offset, double sign,
                    int n, const ArcPoint& left, const ArcPoint& right, double tau0);
  // The turning points of every coordinate and gap in [left, right], and those of every
  // coordinate's rate when the observer wants them.
  void ReportTurningPoints(const SystemArc& arc, const ArcPoint& left, const ArcPoint& right,
                           double time_origin, SystemObserver* observer);
  // Those of f^(order) (order 0: f itself, 1: its rate), reported as `index`'s.
  void TurningPointsIn(const SystemArc& arc, int index, int order, const ArcFunctional& f,
                       const ArcPoint& left, const ArcPoint& right, double time_origin,
                       SystemObserver* observer, int depth);
  const Crossing& Scan(const SystemArc& arc, std::vector<Watched>& watched, double s_max,
                double time_origin, SystemObserver* observer);
  void Deliver(const SystemArc& arc, RegionKey key, double s_end, double time_origin,
               SystemObserver* observer);
  void Switch(const SystemArc& arc, const std::vector<Watched>& watched, const Crossing& crossing,
              double t, SystemPhaseState* state, SystemObserver* observer);

  SystemDynamics dynamics_;
  SolverStatistics statistics_;
  std::string failure_;
  // Scratch points: the scan's two ends, one per subdivision depth of the crossing and
  // the turning-point searches, the root finder's last two iterates (alternately), the
  // samples' and the arc's end.
  ArcPoint scan_left_, scan_right_, scan_end_, sample_point_, end_point_;
  ArcPoint root_points_[2];
  int root_slot_ = 0;
  // The regions' constants, built on first visit; the arc and its watched functions,
  // restarted in place for each arc.
  std::map<RegionKey, std::unique_ptr<RegionArcConstants>> constants_;
  SystemArc arc_;
  std::vector<Watched> watched_;
  Crossing crossing_;
  Eigen::VectorXd shift_;  // a switch's correction direction M^-1 w
  std::vector<ArcPoint> crossing_points_, turning_points_;
};

void SystemExactPropagator::WatchedFunctions(const SystemArc& arc, RegionKey key,
                                             std::vector<Watched>* out) const {
  std::vector<Watched>& watched = *out;
  watched.clear();
  const std::vector<SystemElement>& elements = dynamics_.elements();
  for (int e = 0; e < static_cast<int>(elements.size()); ++e) {
    const SystemElement& el = elements[e];
    const ArcFunctional f = arc.Functional(arc.constants().elements[e]);
    switch (StateOf(key, e)) {
      case ElementState::kFree:
        if (el.has_upper()) watched.push_back({e, ElementState::kUpper, -1.0, el.upper, f});
        if (el.has_lower()) watched.push_back({e, ElementState::kLower, 1.0, el.lower, f});
        break;
      case ElementState::kUpper:
        watched.push_back({e, ElementState::kFree, 1.0, el.upper, f});
        break;
      case ElementState::kLower:
        watched.push_back({e, ElementState::kFree, -1.0, el.lower, f});
        break;
    }
  }
}

double SystemExactPropagator::LocateZero(const SystemArc& arc, const ArcFunctional& f,
                                         double offset, double sign, int n,
                                         const ArcPoint& left, const ArcPoint& right,
                                         double tau0) {
  ++statistics_.root_searches;
  auto value = [&](const ArcPoint& p) { return sign * arc.Value(f, p, n) + offset; };
  double lo_value = value(left);
  // A watched function is >= 0 at the start of its arc (the region says so): a rounding
  // below zero there is zero, as CrossingIn takes it, or the search would look for the
  // sign it already has and return the far end.
  if (left.s == 0.0 && n == 0) lo_value = std::max(lo_value, 0.0);
  // Shifted off zero, so that the finder's "reached the sign of f(hi)" means crossed.
  const bool at_root = lo_value == 0.0;
  if (at_root) {
    lo_value = value(right) < 0.0 ? std::numeric_limits<double>::min()
                                  : -std::numeric_limits<double>::min();
  }
  // Newton from the end nearer the root by its own step (both ends' values and slopes are
  // at hand): a left end at a turning point of the function has no slope to step with.
  const double lo_slope = sign * arc.Value(f, left, n + 1);
  const double hi_value = value(right), hi_slope = sign * arc.Value(f, right, n + 1);
  auto value_and_slope = [&](double s) {
    root_slot_ ^= 1;
    const ArcPoint& p = At(arc, s, &root_points_[root_slot_]);
    return std::pair(value(p), sign * arc.Value(f, p, n + 1));
  };
  const double tolerance = TimeTolerance(tau0 + right.s);
  // The search starts at the root of the Hermite cubic through both ends; the bracket
  // closes onto the side of it that holds the sign change.
  double lo = left.s, hi = right.s;
  const double guess = HermiteRootGuess(lo, hi, lo_value, lo_slope, hi_value, hi_slope);
  // (Not from a left end on the root itself: the cubic's root would be that end.)
  if (hi - lo > tolerance && guess == guess && !at_root) {
    return FindSignChangeWithSlopeFromGuess(value_and_slope, lo, hi, lo_value, guess, tolerance);
  }
  const bool from_right =
      hi_slope != 0.0 && std::abs(hi_value) * std::abs(lo_slope) < std::abs(lo_value) * std::abs(hi_slope);
  return FindSignChangeWithSlopeFrom(value_and_slope, lo, hi, lo_value,
                                     from_right ? hi : lo, from_right ? hi_value : lo_value,
                                     from_right ? hi_slope : lo_slope, tolerance);
}

std::optional<double> SystemExactPropagator::CrossingIn(const SystemArc& arc, const Watched& w,
                                                        const ArcPoint& left,
                                                        const ArcPoint& right, int depth) {
  const double h = right.s - left.s;
  // At the start of an arc every watched phi is >= 0 (the region says so), up to rounding.
  const double phi_left = left.s == 0.0 ? std::max(Phi(arc, w, left, 0), 0.0) : Phi(arc, w, left, 0);
  const double phi_right = Phi(arc, w, right, 0);
  const double rate_left = Phi(arc, w, left, 1), rate_right = Phi(arc, w, right, 1);
  if (phi_left > 0.0 && phi_right > 0.0 &&
      StaysPositive(phi_left, rate_left, phi_right, rate_right, h,
                    arc.DerivativeBound(w.functional, left, 4, h),
                    RoundingOf({w.stop, w.functional.value0, phi_left, phi_right}))) {
    return std::nullopt;
  }
  const double curvature_left = Phi(arc, w, left, 2), curvature_right = Phi(arc, w, right, 2);
  if (KeepsSign(rate_left, curvature_left, rate_right, curvature_right, h,
                arc.DerivativeBound(w.functional, left, 5, h),
                RoundingOf({w.functional.rate0, rate_left, rate_right}))) {
    // Monotone: a crossing is a sign change.
    if (!(phi_left >= 0.0 && phi_right < 0.0)) return std::nullopt;
    return LocateZero(arc, w.functional, -w.sign * w.stop, w.sign, 0, left, right, arc.tau0());
  }
  if (rate_left * rate_right < 0.0 &&
      CannotVanish(curvature_left, curvature_right, h,
                   arc.DerivativeBound(w.functional, left, 4, h))) {
    // One turning point of phi: split there, phi is monotone on each side.
    const double turn = LocateZero(arc, w.functional, 0.0, w.sign, 1, left, right, arc.tau0());
    if (turn > left.s && turn < right.s) {
      ArcPoint& middle = crossing_points_[depth];
      PointInto(arc, turn, &middle);
      if (auto first = CrossingIn(arc, w, left, middle, depth + 1)) return first;
      return CrossingIn(arc, w, middle, right, depth + 1);
    }
  }
  if (depth >= kMaxSubdivisions ||
      BelowResolution(rate_left, h, [&] { return arc.DerivativeBound(w.functional, left, 2, h); },
                      RoundingOf({w.stop, w.functional.value0, phi_left, phi_right}))) {
    if (!(phi_right < 0.0)) return std::nullopt;
    return LocateZero(arc, w.functional, -w.sign * w.stop, w.sign, 0, left, right, arc.tau0());
  }
  const ArcPoint& middle = At(arc, left.s + 0.5 * h, &crossing_points_[depth]);
  if (auto first = CrossingIn(arc, w, left, middle, depth + 1)) return first;
  return CrossingIn(arc, w, middle, right, depth + 1);
}

void SystemExactPropagator::TurningPointsIn(const SystemArc& arc, int index, int order,
                                            const ArcFunctional& f, const ArcPoint& left,
                                            const ArcPoint& right, double time_origin,
                                            SystemObserver* observer, int depth) {
  // g = f^(order): its turning points are the zeros of g' = f^(order + 1).
  const double h = right.s - left.s;
  const double rate_left = arc.Value(f, left, order + 1), rate_right = arc.Value(f, right, order + 1);
  const double curvature_left = arc.Value(f, left, order + 2),
               curvature_right = arc.Value(f, right, order + 2);
  // The rounding of g': from c^T q' and its increments for a position; for a rate, whose
  // q'' has no start value, from its two values and the bound on |q''| at the piece's
  // start (the size of the sums, though not of their largest terms where modes cancel:
  // too small a rounding only costs halvings, which kMaxSubdivisions ends).
  const double rounding =
      order == 0 ? RoundingOf({f.rate0, rate_left, rate_right})
                 : RoundingOf({rate_left, rate_right, arc.DerivativeBound(f, left, 2, 0.0)});
  if (KeepsSign(rate_left, curvature_left, rate_right, curvature_right, h,
                arc.DerivativeBound(f, left, order + 5, h), rounding)) {
    return;
  }
  const bool simple = CannotVanish(curvature_left, curvature_right, h,
                                   arc.DerivativeBound(f, left, order + 4, h));
  if (simple || depth >= kMaxSubdivisions ||
      BelowResolution(curvature_left, h, [&] { return arc.DerivativeBound(f, left, order + 3, h); },
                      rounding)) {
    if (!(rate_left * rate_right < 0.0)) return;
    const double s = LocateZero(arc, f, 0.0, 1.0, order + 1, left, right, arc.tau0());
    const ArcPoint& p = PointAt(arc, s, &sample_point_);
    const double t = time_origin + (arc.tau0() + s);
    if (order == 0) {
      observer->OnTurningPoint(t, index, arc.Value(f, p, 0), rate_left > 0.0);
    } else {
      observer->OnRateTurningPoint(t, index, arc.Value(f, p, 1));
    }
    return;
  }
  const ArcPoint& middle = At(arc, left.s + 0.5 * h, &turning_points_[depth]);
  TurningPointsIn(arc, index, order, f, left, middle, time_origin, observer, depth + 1);
  TurningPointsIn(arc, index, order, f, middle, right, time_origin, observer, depth + 1);
}

void SystemExactPropagator::ReportTurningPoints(const SystemArc& arc, const ArcPoint& left,
                                                const ArcPoint& right, double time_origin,
                                                SystemObserver* observer) {
  const int n = dynamics_.size();
  const bool rates = observer->WantsRateTurningPoints();
  for (int i = 0; i < n; ++i) {
    const ArcFunctional f = arc.Functional(arc.constants().coordinates[i]);
    TurningPointsIn(arc, i, 0, f, left, right, time_origin, observer, 0);
    if (rates) TurningPointsIn(arc, i, 1, f, left, right, time_origin, observer, 0);
  }
  const std::vector<SystemElement>& elements = dynamics_.elements();
  for (int e = 0; e < static_cast<int>(elements.size()); ++e) {
    const ArcFunctional f = arc.Functional(arc.constants().elements[e]);
    TurningPointsIn(arc, n + e, 0, f, left, right, time_origin, observer, 0);
  }
}

// The fastest rate of a region: its largest |lambda| and the forcing's highest harmonic.
double FastestRate(const SystemDynamics& dynamics, const RegionDecomposition& region) {
  double fastest = dynamics.highest_forcing_rate();
  if (region.modes() > 0) fastest = std::max(fastest, region.eigenvalues().cwiseAbs().maxCoeff());
  return fastest;
}

const SystemExactPropagator::Crossing& SystemExactPropagator::Scan(const SystemArc& arc,
                                                            std::vector<Watched>& watched,
                                                            double s_max, double time_origin,
                                                            SystemObserver* observer) {
  const double piece = kPieceRadians / FastestRate(dynamics_, arc.region());
  const bool turning = observer != nullptr && observer->WantsTurningPoints();
  Crossing& crossing = crossing_;  // reused: its list keeps its storage
  crossing.s = std::numeric_limits<double>::infinity();
  crossing.watched.clear();
  ArcPoint& left = scan_left_;
  ArcPoint& right = scan_right_;
  At(arc, 0.0, &left);
  while (left.s < s_max) {
    At(arc, std::min(left.s + piece, s_max), &right);
    for (int i = 0; i < static_cast<int>(watched.size()); ++i) {
      const std::optional<double> s = CrossingIn(arc, watched[i], left, right, 0);
      if (!s) continue;
      const double tolerance = TimeTolerance(arc.tau0() + *s);
      if (*s < crossing.s - tolerance) {
        crossing.s = *s;
        crossing.watched.assign(1, i);
      } else if (*s <= crossing.s + tolerance) {
        crossing.watched.push_back(i);
      }
    }
    if (crossing.watched.empty()) {
      if (turning) ReportTurningPoints(arc, left, right, time_origin, observer);
      std::swap(left, right);
      continue;
    }
    if (turning) {
      PointInto(arc, crossing.s, &scan_end_);
      ReportTurningPoints(arc, left, scan_end_, time_origin, observer);
    }
    return crossing;
  }
  crossing.s = s_max;
  return crossing;
}

void SystemExactPropagator::Deliver(const SystemArc& arc, RegionKey key, double s_end,
                                    double time_origin, SystemObserver* observer) {
  for (;;) {
    const double t = observer->NextSampleTime();
    const double s = (t - time_origin) - arc.tau0();
    if (!(s < s_end)) break;
    const ArcPoint& p = At(arc, std::max(s, 0.0), &sample_point_);
    observer->OnSample(t, key, arc.Displacement(p), arc.Velocity(p), arc.Acceleration(p));
  }
  if (observer->WantsQuadrature()) {
    const double piece = 1.0 / (kQuadraturePiecesPerRadian * FastestRate(dynamics_, arc.region()));
    ForEachQuadratureNode(0.0, s_end, piece, [&](double s, double weight) {
      const ArcPoint& p = At(arc, s, &sample_point_);
      observer->OnQuadratureNode(key, arc.tau0() + s, weight, arc.Displacement(p), arc.Velocity(p));
    });
  }
}

void SystemExactPropagator::Switch(const SystemArc& arc, const std::vector<Watched>& watched,
                                   const Crossing& crossing, double t, SystemPhaseState* state,
                                   SystemObserver* observer) {
  const Eigen::MatrixXd& inverse_mass = dynamics_.inverse_mass();
  static_cast<void>(arc);
  for (const int i : crossing.watched) {
    const Watched& w = watched[i];
    const SystemElement& el = dynamics_.elements()[w.element];
    // Put the gap exactly on the stop it crossed (the root is a few ulps of time off),
    // moving q the least in the kinetic-energy norm: along M^-1 w.
    Eigen::VectorXd& shift = shift_;
    shift.noalias() = inverse_mass * el.direction;
    state->q += (w.stop - el.direction.dot(state->q)) / el.direction.dot(shift) * shift;
    const ElementState before = StateOf(state->region, w.element);
    state->region = WithState(state->region, w.element, w.after);
    if (observer == nullptr) continue;
    if (observer->WantsTangent()) {
      observer->OnSaltation(SystemSaltation(dynamics_, w.element, before, w.after));
    }
    observer->OnSwitch(t, w.element, before, w.after, el.direction.dot(state->v));
  }
}

RunOutcome SystemExactPropagator::Advance(std::int64_t period_index, double tau_begin,
                                          double tau_end, SystemPhaseState* state,
                                          SystemObserver* observer,
                                          const CancellationToken* cancel) {
  const double time_origin = static_cast<double>(period_index) * dynamics_.period();
  double tau = tau_begin;
  int arcs_without_progress = 0;
  while (tau < tau_end) {
    if (IsCancelled(cancel)) return RunOutcome::kCancelled;
    const RegionKey key = state->region;
    const RegionDecomposition& region = dynamics_.Region(key);
    if (!region.failure().empty()) {
      failure_ = "region " + std::to_string(key) + ": " + region.failure();
      return RunOutcome::kSolverFailure;
    }
    arc_.Restart(Constants(key, region), tau, state->q, state->v);
    const SystemArc& arc = arc_;
    WatchedFunctions(arc, key, &watched_);
    ForgetPoints();
    std::vector<Watched>& watched = watched_;
    const Crossing& crossing = Scan(arc, watched, tau_end - tau, time_origin, observer);
    ++statistics_.segments;
    const bool switched = !crossing.watched.empty();
    const double s_end = crossing.s;
    const double tau_next = switched ? tau + s_end : tau_end;
    const ArcPoint& end = PointAt(arc, s_end, &end_point_);
    arc.StateAt(end, &state->q, &state->v);
    if (observer != nullptr) {
      Deliver(arc, key, s_end, time_origin, observer);
      observer->OnArc(key, time_origin + tau, time_origin + tau_next, state->q, state->v);
      if (observer->WantsTangent()) observer->OnTransition(arc.Transition(s_end));
    }
    arcs_without_progress = tau_next > tau ? 0 : arcs_without_progress + 1;
    if (arcs_without_progress > kMaxArcsWithoutProgress) {
      failure_ = "element switching made no progress at t = " +
                 std::to_string(time_origin + tau) + " s";
      return RunOutcome::kSolverFailure;
    }
    tau = std::min(tau_next, tau_end);
    if (switched) Switch(arc, watched, crossing, time_origin + tau, state, observer);
  }
  return RunOutcome::kCompleted;
}

}  // namespace

Eigen::MatrixXd SystemSaltation(const SystemDynamics& dynamics, int element, ElementState before,
                                ElementState after) {
  const int n = dynamics.size();
  const Eigen::Index states = 2 * static_cast<Eigen::Index>(n);
  Eigen::MatrixXd s = Eigen::MatrixXd::Identity(states, states);
  const SystemElement& el = dynamics.elements()[element];
  const double entering = before == ElementState::kFree ? 1.0 : 0.0;
  const double leaving = after == ElementState::kFree ? 1.0 : 0.0;
  // The damping force c_e w w^T q' switches on (entering) or off (leaving).
  s.bottomLeftCorner(n, n) = -(entering - leaving) * el.damping * dynamics.inverse_mass() *
                             el.direction * el.direction.transpose();
  return s;
}

std::unique_ptr<SystemPropagator> MakeSystemExactPropagator(const SystemModel& model) {
  return std::make_unique<SystemExactPropagator>(model);
}

std::unique_ptr<SystemPropagator> MakeSystemPropagator(const SystemModel& model,
                                                       const SolverOptions& solver) {
  if (solver.kind == SolverKind::kCvode) return MakeSystemCvodePropagator(model, solver.cvode);
  return MakeSystemExactPropagator(model);
}

}  // namespace gearrattle::core::internal
