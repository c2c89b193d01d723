// Internal: the search along one arc of the exact solver for the end of the arc (a region
// switch) and, when the observer wants them, the turning points of x, v and a.
//
// Bracketing is what makes or breaks such a solver (a scan that only looks at signs of
// x -+ b misses grazing crossings, where the turning point of the motion just reaches
// the boundary). The arc is cut into pieces on which v has at most one zero (the cuts
// are the caller's: see exact_propagator.cc); the zero is found, which leaves
// sub-pieces on which x is monotone, and on a monotone piece a crossing shows as a sign
// change at its ends (a contact piece that provably cannot separate needs no split). In
// contact the cuts alone do not make a piece simple, so a piece is halved until a chord
// bound proves it is (BoundContactPiece).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "bracketed_root.h"
#include "kinematics.h"
#include "propagator.h"

namespace gearrattle::core::internal {

struct ArcEnd {
  double s = 0.0;         // arc length in time
  bool switched = false;  // a region boundary was crossed at s
  Region next_region = Region::kFreeFlight;
  Kinematics at_end;
};

// Halvings of a contact piece whose chord bound cannot yet exclude a hidden crossing;
// 2^-30 of the step is far below any bounce (contact phases last ~pi / w_d).
inline constexpr int kMaxContactSubdivisions = 30;

// A motion whose closed-form evaluations are counted (SolverStatistics::evaluations): the
// scanner, the samples and the power integrals all evaluate through it.
template <typename Motion>
class CountedMotion {
 public:
  CountedMotion(const Motion& motion, std::int64_t* evaluations)
      : motion_(motion), evaluations_(evaluations) {}
  Kinematics At(double s) const {
    ++*evaluations_;
    return motion_.At(s);
  }
  double ContactHorizon(const Kinematics& k) const { return motion_.ContactHorizon(k); }
  double QuietHorizon(const Kinematics& k) const { return motion_.QuietHorizon(k); }
  double DerivativeBound(int n, const Kinematics& k) const { return motion_.DerivativeBound(n, k); }
  MotionRanges StretchRanges(const Kinematics& k, double span) const {
    return motion_.StretchRanges(k, span);
  }
  const Motion& motion() const { return motion_; }

 private:
  const Motion& motion_;
  std::int64_t* evaluations_;
};

// Searches for critical points put off until the observer has seen the whole period
// (ArcScanner::SearchDeferred): on a cut piece [l, r], those of the kinds in `kinds`
// (bits 1 << CriticalKind), or all of them on a stretch without switches (kinds == 0).
struct DeferredCritical {
  double l, r;
  Kinematics kl, kr;
  unsigned kinds;
};

// Scans one arc. Motion: At(s) -> Kinematics, ContactHorizon/QuietHorizon/
// DerivativeBound/StretchRanges (see contact_motion.h). Cuts: s -> the next cut after s.
template <typename Motion, typename Cuts>
class ArcScanner {
 public:
  // The arc starts at tau0 inside the period that begins at absolute time time_origin,
  // in `region`, and may last up to s_max.
  // Each root search (a switch or a turning point) adds one to *root_searches. Where the
  // observer keeps only the critical points that could matter to it, their searches are
  // appended to *deferred when that is given (SearchDeferred), else pruned on the spot.
  ArcScanner(const Model& model, const Motion& motion, Region region, double tau0,
             double s_max, const Cuts& next_cut, double time_origin,
             PropagationObserver* observer, std::int64_t* root_searches,
             std::vector<DeferredCritical>* deferred = nullptr)
      : model_(model), motion_(motion), region_(region), side_(SideSign(region)), tau0_(tau0),
        s_max_(s_max), next_cut_(next_cut), time_origin_(time_origin), observer_(observer),
        want_critical_(observer != nullptr && observer->WantsCriticalPoints()),
        prune_critical_(want_critical_ && !observer->WantsEveryCriticalPoint()),
        defer_critical_(prune_critical_ && deferred != nullptr),
        b_(model.half_backlash_m), root_searches_(root_searches), deferred_(deferred) {}

  ArcEnd Scan() {
    Kinematics k_left = motion_.At(0.0);
    if (want_critical_) Report(CriticalKind::kArcStart, 0.0, k_left);
    double left = 0.0;
    ArcEnd end;
    while (left < s_max_) {
      if (StrideOverQuietStretch(&left, &k_left)) continue;
      double right = std::min(next_cut_(left), s_max_);
      Kinematics k_right = motion_.At(right);
      if (side_ != 0) BoundContactPiece(left, k_left, &right, &k_right);
      std::optional<Found> turning_point;  // of x on [left, right], when the piece has one
      if (FindSwitchInPiece(left, k_left, right, k_right, &end, &turning_point)) {
        if (want_critical_) {
          // The turning point lies on the arc when the switch came after it.
          const bool before_switch = turning_point && turning_point->s < end.s;
          ReportCritical(left, k_left, end.s, end.at_end, /*r_is_interior=*/false,
                         before_switch ? &*turning_point : nullptr);
          Report(CriticalKind::kArcEnd, end.s, end.at_end);
        }
        return end;
      }
      if (want_critical_) {
        ReportCritical(left, k_left, right, k_right, right < s_max_,
                       turning_point ? &*turning_point : nullptr);
      }
      left = right;
      k_left = k_right;
    }
    end.s = s_max_;
    end.switched = false;
    end.next_region = region_;
    end.at_end = k_left;
    if (want_critical_) Report(CriticalKind::kArcEnd, s_max_, k_left);
    return end;
  }

  // Searches that this arc's scan put off (`items`), in time order, each only if it
  // could still matter.
  void SearchDeferred(std::span<const DeferredCritical> items) {
    for (const DeferredCritical& d : items) {
      if (d.kinds != 0) {
        for (const CriticalSearch& search : kCriticalSearches) {
          if ((d.kinds & KindBit(search.kind)) != 0) SearchCritical(search, d.l, d.kl, d.r, d.kr);
        }
      } else if (observer_->CriticalPointsCouldMatter(region_,
                                                      motion_.StretchRanges(d.kl, d.r - d.l))) {
        ScanTurningPoints(d.l, d.kl, d.r, d.kr, /*now=*/true);
      }
    }
  }

 private:
  // A point found by a root search and the kinematics there.
  struct Found {
    double s;
    Kinematics k;
  };

  double Tolerance(double s) const { return TimeTolerance(tau0_ + s); }

  void Report(CriticalKind kind, double s, const Kinematics& k, bool is_maximum = false) {
    // time_origin + (tau0 + s): the same sum that stamps the next arc's start.
    observer_->OnCriticalPoint(
        kind, MakeSample(model_, time_origin_ + (tau0_ + s), region_, k.x, k.v, k.a), is_maximum);
  }

  // Strides over a stretch where provably no switch happens. True when it moved. The
  // stride is the same whether turning points are wanted or not (they are then searched
  // inside it, ScanTurningPoints), so that the switch searches, and with them where an
  // arc ends and the state there, are the same to the bit: a period walked as the orbit
  // ends where a plain period does.
  bool StrideOverQuietStretch(double* left, Kinematics* k_left) {
    const double horizon = motion_.ContactHorizon(*k_left);
    if (!(horizon > 0.0 && *left + horizon > next_cut_(*left))) return false;
    const double end = std::min(*left + horizon, s_max_);
    const Kinematics k_end = motion_.At(end);
    if (want_critical_) ScanTurningPoints(*left, *k_left, end, k_end);
    *left = end;
    *k_left = k_end;
    return true;
  }

  // The turning points of x, v and a inside [l, r], a stretch without a switch: strides
  // where QuietHorizon proves there are none, cut pieces (at most one zero of each on a
  // piece) where it does not. Deferred, the stretch is skipped whole where StretchRanges
  // proves that nothing on it matters, and otherwise cut as it is here: skipping parts of
  // it would shift the pieces after them, and with them where a flat extremum's search
  // lands (a few ulps in time; the test holds the two to the bit).
  void ScanTurningPoints(double l, Kinematics k_l, double r, const Kinematics& k_r,
                         bool now = false) {
    if (defer_critical_ && !now) {
      deferred_->push_back({l, r, k_l, k_r, /*kinds=*/0});
      return;
    }
    while (l < r) {
      const double quiet = motion_.QuietHorizon(k_l);
      const bool stride = quiet > 0.0 && l + quiet > next_cut_(l);
      const double next = std::min(stride ? l + quiet : next_cut_(l), r);
      const Kinematics k_next = next < r ? motion_.At(next) : k_r;
      if (!stride) ReportCritical(l, k_l, next, k_next, next < s_max_, nullptr, now);
      l = next;
      k_l = k_next;
    }
  }

  // A function f cannot vanish on [l, r] (h = r - l) if f(l) and f(r) share a sign and
  // min |f| exceeds h^2 / 8 max |f''| (f stays above its chord minus that), here by
  // `margin` more.
  static bool CannotVanish(double fl, double fr, double h, double curvature,
                           double margin = 0.0) {
    return fl * fr > 0.0 &&
           std::min(std::abs(fl), std::abs(fr)) > 0.125 * h * h * curvature + margin;
  }

  // A bounce can leave and return between two samples (v with two zeros inside), or a
  // bracket can hold three crossings. The piece is halved until CannotVanish holds for
  // one of: the penetration g (no switch at all), v (g monotone: at most one crossing,
  // seen as a sign change), or a (v monotone: at most one turning point, where the
  // search splits).
  void BoundContactPiece(double left, const Kinematics& k_left, double* right,
                         Kinematics* k_right) const {
    for (int depth = 0; depth < kMaxContactSubdivisions; ++depth) {
      const double h = *right - left;
      if (CannotVanish(side_ * k_left.x - b_, side_ * k_right->x - b_, h,
                        motion_.DerivativeBound(2, k_left)) ||
          CannotVanish(k_left.v, k_right->v, h, motion_.DerivativeBound(3, k_left)) ||
          CannotVanish(k_left.a, k_right->a, h, motion_.DerivativeBound(4, k_left))) {
        return;
      }
      *right = left + 0.5 * h;
      *k_right = motion_.At(*right);
    }
  }

  // Whether the chord bound (CannotVanish) proves that the penetration stays positive on
  // [l, r], by far more than the rounding of x (1e-12 b): then no separation can lie on
  // the piece, whether or not it is split at its turning point, and that turning point
  // matters only to an observer of critical points.
  bool PenetrationCannotVanish(double l, const Kinematics& kl, double r,
                               const Kinematics& kr) const {
    const double gl = side_ * kl.x - b_;
    return gl > 0.0 && CannotVanish(gl, side_ * kr.x - b_, r - l,
                                    motion_.DerivativeBound(2, kl), 1e-12 * b_);
  }

  // Whether the critical point of `kind` on the piece [l, r] could change what the
  // observer keeps (PropagationObserver::CriticalPointsCouldMatter). With M_n the bound
  // on |d^n x / dt^n| over the piece, x, v and a stay within h^2 / 8 M of their chords
  // anywhere on it, and the one that vanishes at the point (v for an extremum of x, ...)
  // is within M h of 0 there, since it has a zero on the piece. Nothing assumes that the
  // piece holds one zero only: the search lands on one of them, whichever it is.
  bool CandidateCouldMatter(CriticalKind kind, double l, const Kinematics& kl, double r,
                            const Kinematics& kr) const {
    if (!prune_critical_) return true;
    const double h = r - l;
    auto bound = [&](int n) { return motion_.DerivativeBound(n, kl); };
    auto chord = [&](double Kinematics::*q, int n) {
      return ChordRange(kl.*q, kr.*q, h, bound(n));
    };
    auto near_zero = [&](int n) { return PaddedRange(-bound(n) * h, bound(n) * h); };
    const bool x_turns = kind == CriticalKind::kXExtremum;
    const bool v_turns = kind == CriticalKind::kVExtremum;
    const MotionRanges ranges{chord(&Kinematics::x, 2),
                              x_turns ? near_zero(2) : chord(&Kinematics::v, 3),
                              v_turns ? near_zero(3) : chord(&Kinematics::a, 4), x_turns};
    return observer_->CriticalPointsCouldMatter(region_, ranges);
  }

  // Splits [left, right] at the turning point of x where it needs one (returned in
  // *turning_point), so that x is monotone on each sub-piece, and looks for a switch on
  // them in time order.
  bool FindSwitchInPiece(double left, const Kinematics& k_left, double right,
                         const Kinematics& k_right, ArcEnd* end,
                         std::optional<Found>* turning_point) {
    double split = right;
    Kinematics k_split = k_right;
    // A contact piece that cannot separate needs its turning point only for an observer
    // of critical points, and one that defers them searches it later if it could matter
    // (SearchDeferred). The bound is asked only where there is a turning point.
    if (k_left.v * k_right.v < 0.0 &&
        !(side_ != 0 && (!want_critical_ || defer_critical_) &&
          PenetrationCannotVanish(left, k_left, right, k_right))) {
      *turning_point = FindZero(&Kinematics::v, &Kinematics::a, left, k_left, right, k_right,
                                /*guess=*/false);
      split = (*turning_point)->s;
      k_split = (*turning_point)->k;
    }
    return FindSwitch(left, k_left, split, k_split, end) ||
           (split < right && FindSwitch(split, k_split, right, k_right, end));
  }

  // Where f changes sign on [l, r] (FindSignChangeWithSlopeFrom's contract: the first
  // point found at which f has reached the sign of f(r)), with `value` giving f and f'
  // from the kinematics. The kinematics at the point returned were evaluated by the search
  // or are an end's: they come back with it instead of being evaluated again.
  //
  // With `guess`, the search starts at the root of the Hermite cubic through both ends
  // (their values and slopes are at hand), good to ~1e-4 of a piece on a scan's short
  // pieces, which saves a Newton step or two. The switches and the turning points of x
  // are searched without it, from the left end as before: the map's switch times, and
  // with them the period counts at the strobe test's rounding floor, stay those of the
  // searches that the pinned references were made with (a guess moves a root by an ulp or
  // two, and a grazing orbit's monodromy moved by 1e-6 with it).
  template <typename Value>
  Found FindSignChangeOf(Value&& value, double l, const Kinematics& kl, double r,
                         const Kinematics& kr, bool guess) const {
    ++*root_searches_;
    const auto [lo_value, lo_slope] = value(kl);
    const auto [hi_value, hi_slope] = value(kr);
    const ReachedSignOfHi crossed{lo_value > 0.0};
    Found at_hi{r, kr};
    auto value_and_slope = [&](double t) {
      const Kinematics k = motion_.At(t);
      const auto f = value(k);
      if (f.first == 0.0 || crossed(f.first)) at_hi = {t, k};
      return f;
    };
    const double tolerance = Tolerance(r);
    const double start = guess && r - l > tolerance
                             ? HermiteRootGuess(l, r, lo_value, lo_slope, hi_value, hi_slope)
                             : std::numeric_limits<double>::quiet_NaN();
    const double s =
        start == start
            ? FindSignChangeWithSlopeFromGuess(value_and_slope, l, r, lo_value, start, tolerance)
            : FindSignChangeWithSlope(value_and_slope, l, r, lo_value, lo_slope, tolerance);
    if (s == at_hi.s) return at_hi;
    if (s == l) return {l, kl};
    return {s, motion_.At(s)};  // not reached: the finder returns a point it holds
  }

  // The zero of a component of the kinematics on [l, r], given its sign change there.
  Found FindZero(double Kinematics::*component, double Kinematics::*slope, double l,
                 const Kinematics& kl, double r, const Kinematics& kr, bool guess) const {
    return FindSignChangeOf(
        [component, slope](const Kinematics& k) { return std::pair(k.*component, k.*slope); },
        l, kl, r, kr, guess);
  }

  // Looks for a switch on [l, r], on which x is monotone.
  bool FindSwitch(double l, const Kinematics& kl, double r, const Kinematics& kr, ArcEnd* end) {
    const bool found = side_ == 0 ? FindContactEntry(l, kl, r, kr, end)
                                  : FindSeparation(l, kl, r, kr, end);
    if (!found) return false;
    end->switched = true;
    return true;
  }

  // In free flight the direction of the piece decides which boundary it can reach. A
  // piece may start *on* that boundary: after a grazing exit the motion dips into the
  // gap by less than rounding (x(turning point) == b) and comes straight back; the
  // switch is then at the piece's start, not never (a strict x < b test let it fly
  // through the tooth).
  bool FindContactEntry(double l, const Kinematics& kl, double r, const Kinematics& kr,
                        ArcEnd* end) const {
    const bool rising = kl.v + kr.v > 0.0;
    double offset = 0.0;
    if (rising && kl.x <= b_ && kr.x >= b_) {
      offset = -b_;
      end->next_region = Region::kDrivingContact;
    } else if (!rising && kl.x >= -b_ && kr.x <= -b_) {
      offset = b_;
      end->next_region = Region::kDrivenContact;
    } else {
      return false;
    }
    const Found entry = FindSignChangeOf(
        [offset](const Kinematics& k) { return std::pair(k.x + offset, k.v); }, l, kl, r, kr,
        /*guess=*/false);
    end->s = entry.s;
    end->at_end = entry.k;
    return true;
  }

  // In contact the penetration g = side x - b >= 0; the teeth separate where it turns
  // negative.
  bool FindSeparation(double l, const Kinematics& kl, double r, const Kinematics& kr,
                      ArcEnd* end) const {
    const double gl = side_ * kl.x - b_;
    const double gr = side_ * kr.x - b_;
    if (!(gl >= 0.0 && gr < 0.0)) return false;
    // Shifted so that the finder's "reached the sign of f(hi)" means g < 0.
    auto g = [this](const Kinematics& k) {
      const double value = side_ * k.x - b_;
      return std::pair(value < 0.0 ? value : std::max(value, std::numeric_limits<double>::min()),
                       side_ * k.v);
    };
    const Found separation = FindSignChangeOf(g, l, kl, r, kr, /*guess=*/false);
    end->s = separation.s;
    end->at_end = separation.k;
    end->next_region = Region::kFreeFlight;
    return true;
  }

  // Interior zeros of v, a and jerk on [l, r] (at most one each on a cut piece). A zero
  // exactly on a cut (in free flight the jerk vanishes with F', a cut) belongs to the
  // piece it ends, unless that is the end of the arc, which is reported anyway.
  // `turning_point`: the zero of v in [l, r] that the switch search found (on [l, r] or
  // on the piece that [l, r] ends early at its switch), not searched again; the others
  // as kCriticalSearches says.
  //
  // Deferring (defer_critical_), what needs no search is reported now and the searches
  // are put off; `now` says that this is the deferred call.
  void ReportCritical(double l, const Kinematics& kl, double r, const Kinematics& kr,
                      bool r_is_interior, const Found* turning_point, bool now = false) {
    unsigned put_off = 0;
    for (const CriticalSearch& search : kCriticalSearches) {
      const double fl = kl.*search.component;
      const double fr = kr.*search.component;
      const bool is_maximum = fl > 0.0;
      if (fr == 0.0 && fl != 0.0 && r_is_interior) {
        Report(search.kind, r, kr, is_maximum);
      } else if (!(fl * fr < 0.0)) {
        continue;
      } else if (search.kind == CriticalKind::kXExtremum && turning_point != nullptr) {
        Report(search.kind, turning_point->s, turning_point->k, is_maximum);
      } else if (defer_critical_ && !now) {
        put_off |= KindBit(search.kind);
      } else {
        SearchCritical(search, l, kl, r, kr);
      }
    }
    if (put_off != 0) deferred_->push_back({l, r, kl, kr, put_off});
  }

  // One kind of critical point: the component that vanishes there and its slope; the
  // extrema of x are searched as the switch search's turning points are, without a guess,
  // those of v and a from the Hermite guess.
  struct CriticalSearch {
    CriticalKind kind;
    double Kinematics::*component;
    double Kinematics::*slope;
    bool guess;
  };
  static constexpr CriticalSearch kCriticalSearches[3] = {
      {CriticalKind::kXExtremum, &Kinematics::v, &Kinematics::a, false},
      {CriticalKind::kVExtremum, &Kinematics::a, &Kinematics::jerk, true},
      {CriticalKind::kAExtremum, &Kinematics::jerk, &Kinematics::snap, true}};
  static constexpr unsigned KindBit(CriticalKind kind) { return 1u << static_cast<unsigned>(kind); }

  // Searches the critical point of search.kind on [l, r], where its component changes
  // sign, and reports it, unless it provably could not matter to the observer.
  void SearchCritical(const CriticalSearch& search, double l, const Kinematics& kl, double r,
                      const Kinematics& kr) {
    const bool is_maximum = kl.*search.component > 0.0;
    if (!CandidateCouldMatter(search.kind, l, kl, r, kr)) return;
    const Found zero = FindZero(search.component, search.slope, l, kl, r, kr, search.guess);
    Report(search.kind, zero.s, zero.k, is_maximum);
  }

  const Model& model_;
  const Motion& motion_;
  const Region region_;
  const int side_;
  const double tau0_;
  const double s_max_;
  const Cuts& next_cut_;
  const double time_origin_;
  PropagationObserver* const observer_;
  const bool want_critical_;
  // Search only the critical points that could matter (CandidateCouldMatter) ...
  const bool prune_critical_;
  // ... and that later, when the observer has seen the whole period (its extremes near
  // their final values, so that most turning points of a ringing contact are proved not
  // to matter without a search): ExactPropagator::SearchDeferredCriticalPoints.
  const bool defer_critical_;
  const double b_;
  std::int64_t* const root_searches_;
  std::vector<DeferredCritical>* const deferred_;
};

}  // namespace gearrattle::core::internal
