// Spectra of steady motion (docs/rattle.md, "Spectra"): a periodic orbit's order spectrum
// against a direct FFT of a finely sampled Simulate of the same orbit, and Welch's
// estimate of motion that never settles against Parseval's theorem on its own samples.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "gearrattle/simulate.h"
#include "gearrattle/spectrum.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// The paper's GSND alpha 0.5 orbit at 20 Hz (period 1, 15 impacts a period): its order
// spectrum from x against the FFT of a(t) and of the mesh force sampled 2^18 times over
// one period of the same orbit by Simulate, an independent path. The direct FFT of a
// converges slowly (a jumps at the switches and spikes in the short contacts): measured
// 9.6e-3, 3.0e-3 and 9.3e-4 of the largest line at 2^16, 2^18 and 2^20 samples, i.e.
// towards the order spectrum; 1e-2 allowed at 2^18. The mesh force's FFT converges
// faster (1.5e-6 at 2^18, 4.8e-7 at 2^20): 1e-5 allowed.
TEST(Spectrum, APeriodicOrbitsOrderSpectrumIsTheFftOfItsMotion) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  SpectrumOptions options;
  options.max_order = 16;
  const SpectrumResult spectrum = ComputeSpectrum(model, options);
  ASSERT_EQ(spectrum.outcome, SteadyOutcome::kConverged);
  ASSERT_EQ(spectrum.basis, SpectrumBasis::kOrders);
  ASSERT_EQ(spectrum.multiplicity, 1);
  ASSERT_EQ(spectrum.lines.size(), 17u);
  EXPECT_DOUBLE_EQ(spectrum.lines[3].order, 3.0);
  EXPECT_DOUBLE_EQ(spectrum.resolution_hz, 20.0);

  SteadyStateOptions steady;
  steady.keep_orbit_samples = false;
  const SteadyStateResult orbit = SolveSteadyState(model, steady);
  constexpr int kSamples = 1 << 18;
  SimulationOptions run;
  run.initial_state = orbit.poincare_points.back();
  run.t_end_s = model.Period();
  run.sample_dt_s = model.Period() / kSamples;
  run.report_events = false;
  CollectingSink sink;
  ASSERT_EQ(Simulate(model, run, &sink).outcome, RunOutcome::kCompleted);
  std::vector<double> a(sink.samples.a_m_s2.begin(), sink.samples.a_m_s2.begin() + kSamples);
  std::vector<double> mesh(kSamples);
  for (int j = 0; j < kSamples; ++j) {
    mesh[static_cast<std::size_t>(j)] = sink.samples.damping_force_n[static_cast<std::size_t>(j)] +
                                        sink.samples.stiffness_force_n[static_cast<std::size_t>(j)];
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> a_fft, mesh_fft;
  fft.fwd(a_fft, a);
  fft.fwd(mesh_fft, mesh);
  double largest_a = 0.0, largest_mesh = 0.0, worst_a = 0.0, worst_mesh = 0.0;
  for (const SpectrumLine& line : spectrum.lines) {
    largest_a = std::max(largest_a, line.acceleration_m_s2);
    largest_mesh = std::max(largest_mesh, line.mesh_force_n);
  }
  for (std::size_t m = 0; m < spectrum.lines.size(); ++m) {
    const double scale = (m == 0 ? 1.0 : 2.0) / kSamples;
    const double a_direct = scale * std::abs(a_fft[m]);
    const double mesh_direct = scale * std::abs(mesh_fft[m]);
    EXPECT_NEAR(spectrum.lines[m].acceleration_m_s2, a_direct, 1e-2 * largest_a) << "order " << m;
    EXPECT_NEAR(spectrum.lines[m].mesh_force_n, mesh_direct, 1e-5 * largest_mesh) << "order " << m;
    worst_a = std::max(worst_a, std::abs(spectrum.lines[m].acceleration_m_s2 - a_direct) / largest_a);
    worst_mesh = std::max(worst_mesh, std::abs(spectrum.lines[m].mesh_force_n - mesh_direct) / largest_mesh);
  }
  // The mean mesh force is the mean load (a has no mean on a periodic orbit).
  EXPECT_NEAR(spectrum.lines[0].mesh_force_n, model.mean_force_n, 1e-9 * model.mean_force_n);
  std::printf("[ measured ] order spectrum against the 2^18-sample FFT: a %.1e, mesh %.1e of "
              "the largest line\n", worst_a, worst_mesh);
}

// 1 kHz, alpha 0.3 never settles: Welch's estimate. Parseval for the Hann window: the
// lines' mean squares (A^2 / 2) add up to 1.5 bins (its noise bandwidth) times the
// variance of a; 10 % allowed for what lies above max_order and the leakage of the
// bins at the edges, measured at ~2 %.
TEST(Spectrum, MotionThatNeverSettlesHasWelchsSpectrumWithItsPower) {
  const Model model = testing::PaperModel(0.3, DampingLaw::kNonlinear, 1000.0);
  SpectrumOptions options;
  options.max_order = 32;
  options.periods = 128;
  options.segment_periods = 16;
  options.steady.max_periods = 500;
  const SpectrumResult spectrum = ComputeSpectrum(model, options);
  ASSERT_EQ(spectrum.outcome, SteadyOutcome::kNotConverged);
  ASSERT_EQ(spectrum.basis, SpectrumBasis::kWelch);
  EXPECT_EQ(spectrum.segments, 15);  // 128 periods in halves of 16-period segments
  EXPECT_DOUBLE_EQ(spectrum.resolution_hz, 1000.0 / 16.0);
  double mean_square = 0.0;
  for (std::size_t b = 1; b < spectrum.lines.size(); ++b) {
    mean_square += 0.5 * spectrum.lines[b].acceleration_m_s2 * spectrum.lines[b].acceleration_m_s2;
  }
  // The variance of the same samples.
  SteadyStateOptions steady = options.steady;
  steady.keep_orbit_samples = false;
  const SteadyStateResult orbit = SolveSteadyState(model, steady);
  SimulationOptions run;
  run.initial_state = orbit.poincare_points.back();
  run.t_end_s = options.periods * model.Period();
  run.sample_dt_s = model.Period() / options.samples_per_period;
  run.report_events = false;
  CollectingSink sink;
  ASSERT_EQ(Simulate(model, run, &sink).outcome, RunOutcome::kCompleted);
  double sum = 0.0, squares = 0.0;
  const std::size_t n = sink.samples.size() - 1;
  for (std::size_t j = 0; j < n; ++j) {
    sum += sink.samples.a_m_s2[j];
    squares += sink.samples.a_m_s2[j] * sink.samples.a_m_s2[j];
  }
  const double variance = squares / n - (sum / n) * (sum / n);
  EXPECT_NEAR(mean_square / 1.5, variance, 0.1 * variance);
  std::printf("[ measured ] Welch: sum of mean squares / 1.5 = %.4g, variance of a = %.4g (%.1f %%)\n",
              mean_square / 1.5, variance, 100.0 * (mean_square / 1.5 / variance - 1.0));
}

TEST(Spectrum, BadOptionsAreNamed) {
  SpectrumOptions options;
  options.max_order = 1000;  // above samples_per_period / 4
  options.periods = 4;       // below segment_periods
  ViolationCollector v;
  options.CheckInto(&v);
  ASSERT_EQ(v.violations().size(), 2u);
  EXPECT_EQ(v.violations()[0].field, "spectrum.max_order");
  EXPECT_EQ(v.violations()[1].field, "spectrum.periods");
}

}  // namespace
}  // namespace gearrattle::core
