// The exact solver's search along one arc (ArcScanner) as the orbit pass runs it, with the
// turning points wanted: every point it reports, and the arc's end, carries the closed
// form's kinematics at that very time (the searches hand back what they evaluated rather
// than evaluating the root again, so a mix-up of points would show here as a difference);
// every turning point is a sign change of its function within a few ulps of time; and
// none is missed, against a dense scan of the signs. Arcs, under both damping laws: a
// ringing contact, a contact that separates, and a free flight that ends on the flank.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "arc_scanner.h"
#include "contact_motion.h"
#include "free_flight_motion.h"
#include "gearrattle/model.h"
#include "test_support.h"

namespace gearrattle::core::internal {
namespace {

struct Reported {
  CriticalKind kind;
  Sample sample;
};

class RecordingObserver final : public PropagationObserver {
 public:
  bool WantsCriticalPoints() const override { return true; }
  void OnCriticalPoint(CriticalKind kind, const Sample& sample, bool /*is_maximum*/) override {
    points.push_back({kind, sample});
  }
  std::vector<Reported> points;
};

// The function whose zero a kind of turning point is, and its slope.
double Component(CriticalKind kind, const Kinematics& k) {
  switch (kind) {
    case CriticalKind::kXExtremum: return k.v;
    case CriticalKind::kVExtremum: return k.a;
    case CriticalKind::kAExtremum: return k.jerk;
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

// Sign changes of each component over `count` equal steps of [0, s_end]: the count of
// turning points a dense scan sees (two zeros closer than a step would hide each other;
// the arcs below keep them far apart).
template <typename Motion>
int DenseSignChanges(const Motion& motion, CriticalKind kind, double s_end, int count) {
  int changes = 0;
  double before = Component(kind, motion.At(0.0));
  for (int i = 1; i <= count; ++i) {
    const double now = Component(kind, motion.At(s_end * i / count));
    if ((before < 0.0 && now > 0.0) || (before > 0.0 && now < 0.0)) ++changes;
    if (now != 0.0) before = now;
  }
  return changes;
}

template <typename Motion, typename Cuts>
void ExpectFaithfulScan(const Model& model, const Motion& raw, Region region, double s_max,
                        const Cuts& cuts, const std::string& what) {
  SCOPED_TRACE(what);
  std::int64_t evaluations = 0, root_searches = 0;
  const CountedMotion<Motion> motion(raw, &evaluations);
  RecordingObserver observer;
  // tau0 = 0 and time origin 0: a reported time is the arc's s itself.
  const ArcEnd end = ArcScanner<CountedMotion<Motion>, Cuts>(model, motion, region, 0.0, s_max,
                                                            cuts, 0.0, &observer, &root_searches)
                         .Scan();
  const Kinematics at_end = raw.At(end.s);
  EXPECT_EQ(end.at_end.x, at_end.x);
  EXPECT_EQ(end.at_end.v, at_end.v);
  EXPECT_EQ(end.at_end.a, at_end.a);

  int found[3] = {0, 0, 0};
  for (const Reported& p : observer.points) {
    const double s = p.sample.t_s;
    const Kinematics k = raw.At(s);
    // The very kinematics of that time, to the bit.
    EXPECT_EQ(p.sample.x_m, k.x) << "at s = " << s;
    EXPECT_EQ(p.sample.v_m_s, k.v) << "at s = " << s;
    EXPECT_EQ(p.sample.a_m_s2, k.a) << "at s = " << s;
    if (p.kind == CriticalKind::kArcStart || p.kind == CriticalKind::kArcEnd) continue;
    ++found[static_cast<int>(p.kind) - static_cast<int>(CriticalKind::kXExtremum)];
    // A sign change within 16 ulps of s on either side: the search closes its bracket to
    // 4 ulps of the time (TimeTolerance), and the slopes here move each function by far
    // more over 16 ulps than its rounding.
    const double h = 16.0 * std::numeric_limits<double>::epsilon() * s;
    const double left = Component(p.kind, raw.At(s - h)), right = Component(p.kind, raw.At(s + h));
    EXPECT_LE(left * right, 0.0) << "at s = " << s << ": no sign change within 16 ulps";
  }
  const double s_end = end.s;
  for (const CriticalKind kind :
       {CriticalKind::kXExtremum, CriticalKind::kVExtremum, CriticalKind::kAExtremum}) {
    const int index = static_cast<int>(kind) - static_cast<int>(CriticalKind::kXExtremum);
    EXPECT_EQ(found[index], DenseSignChanges(raw, kind, s_end, 200000)) << "kind " << index;
  }
  std::printf("[ measured ] %-30s %s after s = %.6g, extrema of x %d, v %d, a %d; "
              "%lld evaluations\n",
              what.c_str(), end.switched ? "switched" : "ran to its end", end.s, found[0],
              found[1], found[2], static_cast<long long>(evaluations));
  EXPECT_GT(found[0] + found[1] + found[2], 0) << "an arc without turning points tests nothing";
}

TEST(ArcScanner, ContactTurningPointsAndSeparationCarryTheClosedFormsKinematics) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const Model model = testing::PaperModel(0.5, law);
    const ContactConstants constants(model);
    const double b = model.half_backlash_m;
    // The exact propagator's contact cuts: an eighth of a half-oscillation.
    const double step = std::numbers::pi / (8.0 * constants.damped_frequency);
    auto cuts = [step](double s) { return s + step; };
    const std::string law_name(ToString(law));
    // Deep in driving contact, started off its static deflection: the transient rings
    // through dozens of turning points of x, v and a over half a period, in contact.
    const ContactMotion ringing(model, constants, +1, 0.3, b + 2.0 * constants.static_deflection,
                                0.05, 0.1 * model.Period());
    ExpectFaithfulScan(model, ringing, Region::kDrivingContact, 0.5 * model.Period(), cuts,
                       "ringing contact, " + law_name);
    // The same ringing start given a whole period: the forcing then pulls the teeth apart
    // (F = F_m + F_p sin(theta) < 0 from theta = 7 pi / 6 at alpha 0.5), so the arc ends
    // at a separation found by the search.
    ExpectFaithfulScan(model, ringing, Region::kDrivingContact, model.Period(), cuts,
                       "separating contact, " + law_name);
  }
}

TEST(ArcScanner, FreeFlightTurningPointsAndEntryCarryTheClosedFormsKinematics) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const Model model = testing::PaperModel(0.5, law);
    // Leaving the driving flank slowly just before the force F = F_m + F_p sin(theta)
    // turns positive (theta = 11 pi / 6 at alpha 0.5): the teeth drift into the gap, turn
    // as F does and strike again.
    const double b = model.half_backlash_m;
    const FreeFlightMotion motion(model, 11.0 * std::numbers::pi / 6.0 - 0.05, b, -0.01, 0.0);
    // Cuts every 1/64 of a forcing period: pieces on which v, a and the jerk (all slow
    // against them in free flight) have at most one zero each.
    const double step = model.Period() / 64.0;
    auto cuts = [step](double s) { return s + step; };
    ExpectFaithfulScan(model, motion, Region::kFreeFlight, model.Period(), cuts,
                       "free flight, " + std::string(ToString(law)));
  }
}

}  // namespace
}  // namespace gearrattle::core::internal
