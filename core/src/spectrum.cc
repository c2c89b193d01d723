#include "gearrattle/spectrum.h"

#include <chrono>
#include <cmath>
#include <complex>
#include <tuple>
#include <unsupported/Eigen/FFT>

#include "gearrattle/simulate.h"
#include "validate_run.h"

namespace gearrattle::core {
namespace {

using Complex = std::complex<double>;

// The forcing's complex line amplitudes C_m (F(t) = Re sum C_m e^(i 2 pi m t / D)) on the
// lines of an orbit of `cycles` base periods: A sin(n W t + phi) = Re(-i A e^(i phi) e^(i n W t)).
std::vector<Complex> ForceLines(const Model& model, int cycles, int lines) {
  std::vector<Complex> c(static_cast<std::size_t>(lines) + 1, 0.0);
  c[0] = model.mean_force_n;
  const auto add = [&](int base_order, double amplitude, double phase) {
    const long m = static_cast<long>(base_order) * cycles;
    if (m <= lines) c[static_cast<std::size_t>(m)] += Complex(0.0, -1.0) * std::polar(amplitude, phase);
  };
  add(model.forcing_cycles, model.force_amplitude_n, model.phase_rad);
  for (const ForceHarmonic& h : model.harmonics) add(h.order, h.amplitude_n, h.phase_rad);
  return c;
}

void OrderSpectrum(const Model& model, const SpectrumOptions& options,
                   const SteadyStateResult& steady, SpectrumResult* out) {
  const int k = steady.multiplicity;
  const std::size_t n = static_cast<std::size_t>(k) * static_cast<std::size_t>(OrderSamplesPerPeriod(model, options));
  std::vector<double> x(steady.orbit.x_m.begin(), steady.orbit.x_m.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<Complex> spectrum;
  Eigen::FFT<double> fft;
  fft.fwd(spectrum, x);
  const double duration = k * model.Period();
  const double f = model.omega_rad_s / (2.0 * M_PI);
  // Lines up to max_order of f: m / D <= max_order f.
  const int lines = static_cast<int>(std::floor(options.max_order * f * duration + 1e-9));
  const std::vector<Complex> force = ForceLines(model, k, lines);
  for (int m = 0; m <= lines; ++m) {
    const Complex xm = spectrum[static_cast<std::size_t>(m)] / static_cast<double>(n) * (m == 0 ? 1.0 : 2.0);
    const double w = 2.0 * M_PI * m / duration;
    const Complex am = -w * w * xm;
    const Complex mesh = force[static_cast<std::size_t>(m)] - model.mass_kg * am;
    out->lines.push_back({m / duration, m / (duration * f), std::abs(am), std::abs(mesh)});
  }
  out->basis = SpectrumBasis::kOrders;
  out->window = "none (the exact lines of the orbit)";
  out->resolution_hz = 1.0 / duration;
}

// Keeps a and the mesh force at the samples.
class SeriesSink final : public TrajectorySink {
 public:
  void OnSamples(const SampleBlock& block) override {
    a.insert(a.end(), block.a_m_s2.begin(), block.a_m_s2.end());
    for (std::size_t i = 0; i < block.size(); ++i) {
      mesh.push_back(block.damping_force_n[i] + block.stiffness_force_n[i]);
    }
  }
  void OnContactEvent(const ContactEvent& /*event*/) override {}
  std::vector<double> a, mesh;
};

RunOutcome WelchSpectrum(const Model& model, const SpectrumOptions& options,
                         const SteadyStateResult& steady, const CancellationToken* cancel,
                         SpectrumResult* out) {
  const double period = model.Period();
  SimulationOptions run;
  run.solver = options.steady.solver;
  run.initial_state = steady.poincare_points.back();  // at a period boundary: phase 0
  run.t_end_s = options.periods * period;
  run.sample_dt_s = period / options.samples_per_period;
  run.report_events = false;
  SeriesSink sink;
  const SimulationSummary summary = Simulate(model, run, &sink, cancel);
  if (summary.outcome != RunOutcome::kCompleted) {
    out->message = summary.message;
    return summary.outcome;
  }
  const std::size_t length =
      static_cast<std::size_t>(options.segment_periods) * static_cast<std::size_t>(options.samples_per_period);
  std::vector<double> window(length);
  double window_sum = 0.0;
  for (std::size_t j = 0; j < length; ++j) {
    window[j] = 0.5 * (1.0 - std::cos(2.0 * M_PI * static_cast<double>(j) / static_cast<double>(length)));
    window_sum += window[j];
  }
  const double f = model.omega_rad_s / (2.0 * M_PI);
  const double segment_time = options.segment_periods * period;
  const int bins = static_cast<int>(std::floor(options.max_order * f * segment_time + 1e-9));
  std::vector<double> power_a(static_cast<std::size_t>(bins) + 1, 0.0), power_mesh = power_a;
  Eigen::FFT<double> fft;
  std::vector<double> segment(length);
  std::vector<Complex> spectrum;
  int segments = 0;
  const std::size_t samples = sink.a.size() - 1;  // the closing sample repeats phase 0
  double mean_a = 0.0, mean_mesh = 0.0;
  for (std::size_t start = 0; start + length <= samples; start += length / 2, ++segments) {
    for (const auto& [series, power, mean] :
         {std::tuple{&sink.a, &power_a, &mean_a}, std::tuple{&sink.mesh, &power_mesh, &mean_mesh}}) {
      // Each segment's mean is taken out before the window (else the Hann window's main
      // lobe carries it into the first bin) and reported as the line at 0.
      double segment_mean = 0.0;
      for (std::size_t j = 0; j < length; ++j) segment_mean += (*series)[start + j];
      segment_mean /= static_cast<double>(length);
      *mean += segment_mean;
      for (std::size_t j = 0; j < length; ++j) segment[j] = ((*series)[start + j] - segment_mean) * window[j];
      fft.fwd(spectrum, segment);
      for (int b = 1; b <= bins; ++b) (*power)[static_cast<std::size_t>(b)] += std::norm(spectrum[static_cast<std::size_t>(b)]);
    }
  }
  out->lines.push_back({0.0, 0.0, std::abs(mean_a) / segments, std::abs(mean_mesh) / segments});
  for (int b = 1; b <= bins; ++b) {
    const double scale = 2.0 / window_sum;
    const auto amplitude = [&](const std::vector<double>& power) {
      return scale * std::sqrt(power[static_cast<std::size_t>(b)] / segments);
    };
    out->lines.push_back({b / segment_time, b / (segment_time * f), amplitude(power_a), amplitude(power_mesh)});
  }
  out->basis = SpectrumBasis::kWelch;
  out->window = "hann, 50 % overlap";
  out->resolution_hz = 1.0 / segment_time;
  out->segments = segments;
  return RunOutcome::kCompleted;
}

}  // namespace

// 64 per natural period: past w_n, where the contacts ring, x's coefficients fall like
// m^-3, so the aliasing is below 64^-3 = 4e-6 of the ringing.
int OrderSamplesPerPeriod(const Model& model, const SpectrumOptions& options) {
  const double ringing = model.NaturalFrequency() * model.Period() / (2.0 * M_PI);
  const double wanted = std::ceil(64.0 * ringing);
  return wanted < 1e9 ? std::max(options.samples_per_period, static_cast<int>(wanted)) : 1000000000;
}

std::string_view ToString(SpectrumBasis basis) {
  return basis == SpectrumBasis::kOrders ? "orders" : "welch";
}

void SpectrumOptions::CheckInto(ViolationCollector* v) const {
  steady.CheckInto(v);
  v->RequireIntInRange("spectrum.samples_per_period", samples_per_period, 8, 65536);
  v->RequireIntInRange("spectrum.max_order", max_order, 1, samples_per_period / 4);
  v->RequireIntInRange("spectrum.segment_periods", segment_periods, 1, 100000);
  v->RequireIntInRange("spectrum.periods", periods, segment_periods, 10000000);
}

SpectrumResult ComputeSpectrum(const Model& model, const SpectrumOptions& options,
                               const CancellationToken* cancel) {
  internal::ValidateRun(model, options);
  const auto started = std::chrono::steady_clock::now();
  SteadyStateOptions steady = options.steady;
  steady.samples_per_period = OrderSamplesPerPeriod(model, options);
  steady.keep_orbit_samples = true;
  steady.compute_envelopes = false;  // the spectrum is of the samples; nothing keeps them
  const SteadyStateResult orbit = SolveSteadyState(model, steady, cancel);
  SpectrumResult out;
  out.outcome = orbit.outcome;
  out.message = orbit.message;
  out.multiplicity = orbit.multiplicity;
  if (orbit.converged()) {
    OrderSpectrum(model, options, orbit, &out);
  } else if (orbit.outcome == SteadyOutcome::kNotConverged) {
    const RunOutcome run = WelchSpectrum(model, options, orbit, cancel, &out);
    if (run == RunOutcome::kCancelled) out.outcome = SteadyOutcome::kCancelled;
    if (run == RunOutcome::kSolverFailure) out.outcome = SteadyOutcome::kSolverFailure;
  }
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace gearrattle::core
