// The contact samples' walk (ContactSampleWalk: equally spaced samples by rotations of
// the phasors) against the closed form it stands in for, on arcs of a few forcing
// periods, with the paper's forcing and with two engine orders beside it, under both
// damping laws. The walks' rounding is a few ulps a step, restarted
// every 32 steps, so they agree with At to round-off of the motion's scales: 1e-13 of b
// for x, of b w_n for v and of b w_n^2 for a (measured: below 1e-14 of each).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "contact_motion.h"
#include "gearrattle/model.h"
#include "test_support.h"

namespace gearrattle::core::internal {
namespace {

Model WalkModel(DampingLaw law, bool harmonics) {
  Model model = testing::PaperModel(0.5, law);
  if (harmonics) {
    model.harmonics.push_back({2, 150.0, 0.4});
    model.harmonics.push_back({3, 60.0, -1.1});
  }
  return model;
}

struct Worst {
  double x = 0.0, v = 0.0, a = 0.0;
};

// Walks `count` samples spaced `step` from `first` and records the largest differences
// from At, in units of b, b w_n and b w_n^2.
template <typename Walk, typename Motion>
Worst Compare(Walk* walk, const Motion& motion, const Model& model, double first, double step,
              int count) {
  const double b = model.half_backlash_m, wn = model.NaturalFrequency();
  Worst worst;
  for (int i = 0; i < count; ++i) {
    const double s = first + step * i;
    const Kinematics walked = walk->At(s), closed = motion.At(s);
    worst.x = std::max(worst.x, std::abs(walked.x - closed.x) / b);
    worst.v = std::max(worst.v, std::abs(walked.v - closed.v) / (b * wn));
    worst.a = std::max(worst.a, std::abs(walked.a - closed.a) / (b * wn * wn));
  }
  return worst;
}

void ExpectRoundOff(const Worst& w, const std::string& what) {
  std::printf("[ measured ] %-34s x %.1e b, v %.1e b w_n, a %.1e b w_n^2\n", what.c_str(), w.x, w.v, w.a);
  EXPECT_LE(w.x, 1e-13) << what;
  EXPECT_LE(w.v, 1e-13) << what;
  EXPECT_LE(w.a, 1e-13) << what;
}

TEST(SampleWalk, ContactSamplesAreTheClosedFormsToRoundOff) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (const bool harmonics : {false, true}) {
      const Model model = WalkModel(law, harmonics);
      const ContactConstants constants(model);
      const double period = model.Period();
      // Deep in driving contact, started off its static deflection so that the transient rings.
      const double b = model.half_backlash_m;
      const ContactMotion motion(model, constants, +1, 0.3, b + 2.0 * constants.static_deflection, 0.05, 0.1 * period);
      ContactSampleWalk walk(motion);
      // From the arc's start (s = 0 is the start state itself), 2048 samples a period for 3 periods.
      const Worst w = Compare(&walk, motion, model, 0.0, period / 2048.0, 3 * 2048);
      ExpectRoundOff(w, std::string("contact ") + std::string(ToString(law)) + (harmonics ? " + orders 2, 3" : ""));
      EXPECT_EQ(walk.At(0.0).x, motion.At(0.0).x);  // a walk restarted at the start is exact there
    }
  }
}

// Samples that are not equally spaced (a step changed, a sample skipped) restart the
// walk on the closed form: still the closed form's values.
TEST(SampleWalk, AnUnevenSpacingRestartsOnTheClosedForm) {
  const Model model = WalkModel(DampingLaw::kNonlinear, true);
  const ContactConstants constants(model);
  const double b = model.half_backlash_m, h = model.Period() / 2048.0;
  const ContactMotion motion(model, constants, -1, 2.0, -b - constants.static_deflection, 0.01, 0.0);
  ContactSampleWalk walk(motion);
  double worst = 0.0;
  for (const double s : {h, 2 * h, 3 * h, 5 * h, 6 * h, 6.5 * h, 7 * h, 40 * h, 41 * h}) {
    worst = std::max(worst, std::abs(walk.At(s).x - motion.At(s).x) / b);
  }
  EXPECT_LE(worst, 1e-13);
}

}  // namespace
}  // namespace gearrattle::core::internal
