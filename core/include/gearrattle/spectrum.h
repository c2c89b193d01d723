// The spectrum of a gear pair's steady motion (docs/rattle.md, "Spectra"): the amplitude
// of the gear coordinate's acceleration and of the mesh force against frequency and
// order of the forcing frequency.
//
// A periodic orbit (period D = k T) has lines at the multiples m / D: its order spectrum.
// x is C^1 (x and x' are continuous through the switches), so its Fourier coefficients
// fall like m^-3; they come from a DFT of the orbit's x, whose aliasing is below
// (m / S)^3 of them for S samples per period, and the acceleration's and the mesh force's
// follow exactly from the equation of motion: a_m = -(2 pi m / D)^2 x_m (x and x' are
// periodic, so the switch terms cancel) and mesh_m = F_m - m_e a_m, with F_m the
// forcing's own lines. S is at least 64 samples per natural period (the contacts ring at
// w_n; past it the m^-3 fall sets in). A DFT of a(t) itself converges like 1/S only (a
// jumps at the switches under GSND and spikes in short contacts).
//
// Motion that never settles has a continuous spectrum: Welch's estimate over `periods`
// periods after the steady-state run, Hann-windowed segments of `segment_periods`
// periods overlapping by half, the amplitude of a line at the centre of a bin
// (2 |X| / sum(w), the power averaged over the segments); the resolution is
// 1 / (segment_periods T).
#pragma once

#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {

struct SpectrumOptions {
  SteadyStateOptions steady;     // the steady state the spectrum is of
  int max_order = 32;            // lines up to this order of the forcing frequency
  int samples_per_period = 256;  // of T, for the segments (the DFT takes >= 64 per 2 pi / w_n)
  int periods = 256;             // never settling: the periods analysed
  int segment_periods = 16;      // and each segment's length (the resolution f / this)
  // "spectrum.*" and the steady options' names.
  void CheckInto(ViolationCollector* violations) const;
};

enum class SpectrumBasis { kOrders, kWelch };
std::string_view ToString(SpectrumBasis basis);

struct SpectrumLine {
  double frequency_hz = 0.0;
  double order = 0.0;              // frequency / (w / 2 pi)
  double acceleration_m_s2 = 0.0;  // amplitude (the mean for the line at 0)
  double mesh_force_n = 0.0;
};

struct SpectrumResult {
  SteadyOutcome outcome = SteadyOutcome::kNotConverged;
  std::string message;
  int multiplicity = -1;  // k of a periodic orbit
  SpectrumBasis basis = SpectrumBasis::kOrders;
  std::string window;         // "none (exact lines of the orbit)" or "hann, 50 % overlap"
  double resolution_hz = 0.0;  // 1 / D, or 1 / segment length
  int segments = 0;            // Welch's segments (0 for an order spectrum)
  std::vector<SpectrumLine> lines;
  double wall_time_s = 0.0;
};

// The samples per period T of the steady orbit whose x the order spectrum transforms:
// options.samples_per_period, and at least 64 per period of the natural frequency.
// Services check k times it against their orbit limits.
int OrderSamplesPerPeriod(const Model& model, const SpectrumOptions& options);

// Throws InvalidInputError for an invalid model or options.
SpectrumResult ComputeSpectrum(const Model& model, const SpectrumOptions& options,
                               const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
