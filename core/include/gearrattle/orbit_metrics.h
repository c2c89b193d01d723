// Metrics of one steady orbit (k forcing periods), as used by the paper's figures.
#pragma once

#include <string_view>
#include <vector>

#include "gearrattle/types.h"

namespace gearrattle::core {

struct Extremum {
  double t_s = 0.0;
  double value = 0.0;
  bool is_maximum = true;
};

struct OrbitMetrics {
  ImpactStatus status = ImpactStatus::kNoContact;
  double duration_s = 0.0;     // k T

  // Contact entries over the whole orbit; bounce trains count every entry.
  int entries_driving = 0;
  int entries_driven = 0;
  std::vector<double> impact_velocities_driving_m_s;  // v at each entry, in time order
  std::vector<double> impact_velocities_driven_m_s;

  // Fractions of the orbit's time spent in each region (they sum to 1).
  double fraction_driving_contact = 0.0;
  double fraction_free_flight = 0.0;
  double fraction_driven_contact = 0.0;

  // Sup and inf over the orbit; for the acceleration they include the one-sided limits
  // at the switches, where x'' jumps by c x' / m under non-linear damping.
  double x_max_m = 0.0;
  double x_min_m = 0.0;
  double a_max_m_s2 = 0.0;
  double a_min_m_s2 = 0.0;
  double t_x_max_s = 0.0, t_x_min_s = 0.0, t_a_max_s = 0.0, t_a_min_s = 0.0;

  // Root mean square over time, from the orbit samples (uniform in time, periodic
  // trapezoidal rule; SteadyStateOptions::samples_per_period sets the density).
  double x_rms_m = 0.0;
  double a_rms_m_s2 = 0.0;

  // Rattle (docs/rattle.md): contact entries per second on each side; the RMS and the
  // largest |v| at entry over both sides; the kinetic energy of relative motion brought
  // into the contacts per second, sum 1/2 m v^2 / duration (W); the mean power the
  // forcing puts in, (1/D) int F(t) x' dt, and the mean power the damping takes out,
  // (1/D) int c x'^2 dt (equal on a periodic orbit: the spring is conservative); and the
  // rattle index, the impact energy rate as a level, 10 log10(1 + P / 1 pW) dB.
  double impact_rate_driving_hz = 0.0;
  double impact_rate_driven_hz = 0.0;
  double impact_velocity_rms_m_s = 0.0;
  double impact_velocity_max_m_s = 0.0;
  double impact_energy_rate_w = 0.0;
  double input_power_w = 0.0;
  double dissipated_power_w = 0.0;
  double rattle_index = 0.0;  // RattleIndex(impact_energy_rate_w)

  // How close the orbit comes to changing its sequence of arcs: the smallest distance
  // from a turning point of x to the boundary |x| = b nearest to it (a free flight that
  // almost touches, a contact that almost separates); b when it is at least that.
  // Below kGrazingTolerance b (floquet.h) the orbit is grazing.
  double grazing_margin_m = 0.0;

  // Largest magnitudes of the two mesh forces over the orbit.
  double peak_damping_force_n = 0.0;
  double peak_stiffness_force_n = 0.0;

  // Envelope: the sequence of local extrema of x and of a over the orbit (paper,
  // figures 5 and 8), in time order; switch points where a jumps are included for a.
  std::vector<Extremum> x_envelope;
  std::vector<Extremum> a_envelope;
};

// What a steady result's metrics are: exact over one period-k orbit, or averaged over
// many periods of motion that does not repeat (docs/rattle.md, "Averaged metrics").
enum class MetricsBasis { kPeriodic, kAveraged };
std::string_view ToString(MetricsBasis basis);

// One standard error of each averaged rattle metric, by batch means: the spread of the
// metric over equal batches of the averaged periods, over sqrt(batches).
struct MetricsUncertainty {
  double impact_rate_driving_hz = 0.0;
  double impact_rate_driven_hz = 0.0;
  double impact_velocity_rms_m_s = 0.0;
  double impact_energy_rate_w = 0.0;
  double input_power_w = 0.0;
  double dissipated_power_w = 0.0;
  double rattle_index = 0.0;
};

// The impact status of an orbit from its entries and its time fractions (docs/model.md).
ImpactStatus ImpactStatusOf(const OrbitMetrics& metrics);

// The rattle index of an impact energy rate P (W): 10 log10(1 + P / 1 pW) dB, a level
// of the kinetic energy brought into the contacts per second (docs/rattle.md). 0 for an
// orbit without impacts; sums of gears take the index of their summed P.
double RattleIndex(double impact_energy_rate_w);

}  // namespace gearrattle::core
