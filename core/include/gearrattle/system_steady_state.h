// The steady state of a coupled system (gearrattle/system.h) by the stroboscopic map,
// with the metrics of its orbit per coordinate and per clearance element, its powers and
// its Floquet multipliers (docs/systems.md). The same iteration as the gear pair's.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/system.h"

namespace gearrattle::core {

struct SystemSteadyOptions {
  SolverOptions solver;
  std::vector<double> initial_q;  // N entries at t = 0 (empty: zero)
  std::vector<double> initial_v;  // N entries (empty: zero)
  int max_periods = 2000;
  int max_multiplicity = 16;
  // Converged with period k when, for k consecutive strobe points, every coordinate and
  // every gap repeats within this many length units and every velocity within it times
  // the system's fastest natural rate. 0: the solver's default, 1e-13 (exact) or 1e-9
  // (CVODE) of the clearances' length scale (SystemLengthScale).
  double tolerance = 0.0;
  bool compute_floquet = true;
  // Newton steps on the stroboscopic map once it contracts onto a period-1 orbit
  // (strobe_accelerator.h): the same orbit in a third of the periods. false: plain
  // iteration only.
  bool newton_acceleration = true;
  // When no period-k repetition is found: 0, the metrics are those of the last period
  // walked; > 0, they are averaged over this many more periods (motion that does not
  // repeat: chaos, quasi-periodic rattle), and the result says so (averaged_periods).
  int average_periods = 0;
  // Whether the orbit's description finds every coordinate's rate extrema
  // (CoordinateMetrics::velocity_max/min): a search for the zeros of q'' on every arc,
  // 3 to 6 % of a system's steady state, so only where asked (a driveline's bodies).
  bool rate_extrema = false;
  // Records every violation ("options.*", "initial_state.q[i]", ...), given N.
  void CheckInto(ViolationCollector* violations, int coordinates) const;
};

struct CoordinateMetrics {
  std::string name;
  double max = 0.0, min = 0.0;
  double rms = 0.0;  // sqrt((1/D) int q^2 dt)
  // |Q_k|, Q_k = (2/D) int q e^(-i k w t) dt over the orbit (k = 0: the mean, (1/D) int q),
  // k = 0..8 in multiples of the forcing frequency.
  std::array<double, 9> fourier_amplitudes{};
  // Q_k themselves (Q_0 = (1/D) int q), so that q ~ Q_0 + sum_k Re(Q_k e^(i k w t)):
  // the phases a driveline's powers are computed from (driveline.h).
  std::array<std::complex<double>, 9> fourier_coefficients{};
  double velocity_rms = 0.0;  // sqrt((1/D) int q'^2 dt)
  // Extrema of q' over the orbit, with SystemSteadyOptions::rate_extrema (else 0).
  double velocity_max = 0.0, velocity_min = 0.0;
};

struct ClearanceMetrics {
  std::string name;
  int entries_upper = 0, entries_lower = 0;
  double contact_fraction_upper = 0.0, contact_fraction_lower = 0.0;
  double impact_rate_hz = 0.0;        // entries per unit time, both stops
  double impact_velocity_rms = 0.0;   // of |w . q'| at entry, both stops
  double impact_velocity_max = 0.0;
  double dissipated_power_w = 0.0;    // (1/D) int c_e (w . q')^2 dt while in contact
};

struct SystemMultiplier {
  double re = 0.0, im = 0.0;
  double log_modulus = 0.0;
};

struct SystemFloquet {
  bool computed = false;
  std::vector<SystemMultiplier> multipliers;  // 2N, largest modulus first
  double log_determinant = 0.0;
  bool stable = false;   // every |mu| < 1
  bool grazing = false;  // a gap turns within kGrazingTolerance of the length scale of a stop
};

struct SystemSteadyResult {
  SteadyOutcome outcome = SteadyOutcome::kNotConverged;
  std::string message;
  int periods_to_converge = -1;
  // Newton steps taken on the way (SystemSteadyOptions); -k when k steps led to an
  // unstable orbit and the result is the plain iteration's, run again from the start.
  int newton_steps = 0;
  int multiplicity = -1;
  // The k strobe states (q then q', 2N each), the last at t = n T.
  std::vector<std::vector<double>> strobe_states;
  double duration_s = 0.0;  // k T, or the averaging's time
  // > 0: not converged, and the metrics are averages over this many periods after the
  // iteration's last (SystemSteadyOptions::average_periods).
  int averaged_periods = 0;
  std::vector<CoordinateMetrics> coordinates;
  std::vector<ClearanceMetrics> clearances;
  double input_power_w = 0.0;       // (1/D) int q'^T f dt
  double dissipated_power_w = 0.0;  // (1/D) int q'^T C_R q' dt, the elements' included
  double grazing_margin = 0.0;      // smallest |gap - stop| at a gap's turning point
  SystemFloquet floquet;
  SolverStatistics statistics;
  double wall_time_s = 0.0;
  bool converged() const { return outcome == SteadyOutcome::kConverged; }
};

// The clearances' length scale: the largest stop distance |u|, |l| and width u - l over
// the elements (1 when there is none, or all are zero).
double SystemLengthScale(const SystemModel& system);

// Throws InvalidInputError for an invalid system or options.
SystemSteadyResult SolveSystemSteadyState(const SystemModel& system,
                                          const SystemSteadyOptions& options,
                                          const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
