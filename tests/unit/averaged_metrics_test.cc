// Metrics of motion that does not repeat, averaged by batch means (docs/rattle.md,
// "Averaged metrics"): on a periodic orbit the averages are the exact metrics and their
// uncertainty vanishes; on a chaotic attractor two starts agree within the stated
// uncertainties, which fall as 1/sqrt(periods).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// Forced averaging of the paper's period-1 orbits: twenty identical batches of the same
// orbit. 1e-12 relative: sums of twenty equal terms, divided again (round-off only).
TEST(AveragedMetrics, OnAPeriodicOrbitTheyAreTheExactMetrics) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    SCOPED_TRACE(std::string(ToString(law)));
    const Model model = testing::PaperModel(0.5, law);
    SteadyStateOptions options;
    options.samples_per_period = 64;  // the averaged basis's RMS density, for equal RMS
    options.keep_orbit_samples = false;
    const SteadyStateResult exact = SolveSteadyState(model, options);
    ASSERT_TRUE(exact.converged());
    EXPECT_EQ(exact.metrics_basis, MetricsBasis::kPeriodic);
    options.basis = MetricsBasis::kAveraged;
    options.average_periods = 200;
    const SteadyStateResult averaged = SolveSteadyState(model, options);
    ASSERT_TRUE(averaged.converged());
    ASSERT_EQ(averaged.metrics_basis, MetricsBasis::kAveraged);
    EXPECT_EQ(averaged.averaged_periods, 200);
    const OrbitMetrics& e = exact.metrics;
    const OrbitMetrics& a = averaged.metrics;
    const auto near = [](double got, double want) {
      EXPECT_NEAR(got, want, 1e-12 * std::abs(want) + 1e-300);
    };
    near(a.impact_rate_driving_hz, e.impact_rate_driving_hz);
    near(a.impact_rate_driven_hz, e.impact_rate_driven_hz);
    near(a.impact_velocity_rms_m_s, e.impact_velocity_rms_m_s);
    near(a.impact_energy_rate_w, e.impact_energy_rate_w);
    near(a.input_power_w, e.input_power_w);
    near(a.dissipated_power_w, e.dissipated_power_w);
    near(a.rattle_index, e.rattle_index);
    near(a.x_rms_m, e.x_rms_m);
    near(a.fraction_driving_contact, e.fraction_driving_contact);
    EXPECT_EQ(a.x_max_m, e.x_max_m);
    EXPECT_EQ(a.entries_driving, 200 * e.entries_driving);
    EXPECT_EQ(a.status, e.status);
    const MetricsUncertainty& u = averaged.uncertainty;
    EXPECT_LE(u.impact_energy_rate_w, 1e-12 * e.impact_energy_rate_w);
    EXPECT_LE(u.impact_rate_driving_hz, 1e-12 * e.impact_rate_driving_hz);
    EXPECT_LE(u.input_power_w, 1e-12 * std::abs(e.input_power_w));
    EXPECT_LE(u.rattle_index, 1e-12 * e.rattle_index);
  }
}

SteadyStateResult Chaotic(double x0, int periods) {
  Model model = testing::PaperModel(0.3, DampingLaw::kNonlinear, 1000.0);
  SteadyStateOptions options;
  options.initial_state.x_m = x0;
  options.keep_orbit_samples = false;
  options.average_periods = periods;
  return SolveSteadyState(model, options);
}

// The case: 1 kHz, alpha 0.3, GSND, which never repeats. From two starts the
// averages over 4,000 periods agree within three combined standard errors; from 1,000 to
// 16,000 periods the error falls by about 4 (1/sqrt(N): the factor is measured, 2.5 to 6
// allowed, the spread of a standard error estimated from 20 batches being ~16 %).
TEST(AveragedMetrics, OnAChaoticAttractorTwoStartsAgreeWithinTheirUncertainty) {
  const SteadyStateResult a = Chaotic(0.0, 4000);
  const SteadyStateResult b = Chaotic(20e-6, 4000);
  ASSERT_EQ(a.outcome, SteadyOutcome::kNotConverged);
  ASSERT_EQ(a.metrics_basis, MetricsBasis::kAveraged);
  ASSERT_EQ(b.metrics_basis, MetricsBasis::kAveraged);
  EXPECT_EQ(a.averaged_periods, 4000);
  const auto agree = [](double x, double ux, double y, double uy, const char* what) {
    EXPECT_LT(std::abs(x - y), 3.0 * std::hypot(ux, uy)) << what << ": " << x << " +- " << ux
                                                         << " vs " << y << " +- " << uy;
    EXPECT_GT(ux, 0.0) << what;
  };
  agree(a.metrics.impact_energy_rate_w, a.uncertainty.impact_energy_rate_w,
        b.metrics.impact_energy_rate_w, b.uncertainty.impact_energy_rate_w, "energy rate");
  agree(a.metrics.impact_rate_driving_hz, a.uncertainty.impact_rate_driving_hz,
        b.metrics.impact_rate_driving_hz, b.uncertainty.impact_rate_driving_hz, "driving rate");
  agree(a.metrics.input_power_w, a.uncertainty.input_power_w, b.metrics.input_power_w,
        b.uncertainty.input_power_w, "input power");
  // Power balance holds for the average as well, to its uncertainty.
  EXPECT_LT(std::abs(a.metrics.input_power_w - a.metrics.dissipated_power_w),
            3.0 * std::hypot(a.uncertainty.input_power_w, a.uncertainty.dissipated_power_w) +
                1e-9 * a.metrics.input_power_w);

  const SteadyStateResult shorter = Chaotic(0.0, 1000);
  const SteadyStateResult longer = Chaotic(0.0, 16000);
  const double ratio = shorter.uncertainty.impact_energy_rate_w / longer.uncertainty.impact_energy_rate_w;
  EXPECT_GT(ratio, 2.5);
  EXPECT_LT(ratio, 6.0);
  std::printf("[ measured ] energy rate %.4g +- %.2g W and %.4g +- %.2g W from two starts; "
              "driving impacts %.1f +- %.1f /s; error ratio 1000/16000 periods %.2f (4 ideal)\n",
              a.metrics.impact_energy_rate_w, a.uncertainty.impact_energy_rate_w,
              b.metrics.impact_energy_rate_w, b.uncertainty.impact_energy_rate_w,
              a.metrics.impact_rate_driving_hz, a.uncertainty.impact_rate_driving_hz, ratio);
}

TEST(AveragedMetrics, BadAveragingOptionsAreNamed) {
  SteadyStateOptions options;
  options.average_periods = 5;
  options.average_transient_periods = -1;
  ViolationCollector v;
  options.CheckInto(&v);
  ASSERT_EQ(v.violations().size(), 2u);
  EXPECT_EQ(v.violations()[0].field, "options.average_periods");
  EXPECT_EQ(v.violations()[1].field, "options.average_transient_periods");
}

}  // namespace
}  // namespace gearrattle::core
