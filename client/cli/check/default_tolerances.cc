#include "default_tolerances.h"

#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>

namespace gearrattle::cli {
namespace {

using Match = ToleranceRule::Match;
using Unit = ToleranceRule::Unit;
using When = ToleranceRule::When;

constexpr const char* kDiscrete =
    "a discrete result: any change is another orbit or another convergence history";
constexpr const char* kOtherNumbers =
    "computed in double precision through a few well-conditioned steps";

// The rattle metrics (issue 13) of a steady orbit and of a gearbox's totals: the energy
// the impacts bring per second, the rattle index in dB, the powers of forcing and damping.
void AddEnergyRules(std::vector<ToleranceRule>* rules) {
  rules->push_back({Match::kName, "impact_energy_rate_w", Unit::kRelative, 1e-6,
                    "a sum of 1/2 m v^2 over the entries: the velocities' bound of 1e-9 b w_n "
                    "is 1e-9 relative only for entries near b w_n; 1e-6 leaves room for "
                    "entries 1000 times softer"});
  rules->push_back({Match::kName, "rattle_index", Unit::kAbsolute, 1e-5,
                    "10 log10(1 + E / 1 pW) dB moves by at most 4.34 dB times the relative "
                    "change of the impact energy rate E, whose bound is 1e-6"});
  ToleranceRule powers{Match::kSuffix, "_power_w", Unit::kLargestOf, 1e-9,
                       "the forcing's and the damping's mean powers balance over a periodic "
                       "orbit (with a driveline's load power beside them): 1e-9 of the larger "
                       "of input and dissipated power, the row's own (a contact's share first) "
                       "or else its holder's, bounds each, also one that the balance makes 0"};
  powers.sources = {"input_power_w", "dissipated_power_w"};
  rules->push_back(powers);
}

// Averages over motion that does not repeat, each with its standard error in the row: a
// re-run from another start (or on another machine, whose rounding sends a chaotic
// trajectory elsewhere) differs by about sqrt(2) errors; 4 sqrt(2) errors makes a false
// mismatch a 5e-5 event per field (the estimate of the error from 20 batches itself
// scatters by ~16 %).
void AddAveragedRules(std::vector<ToleranceRule>* rules, std::initializer_list<const char*> fields) {
  for (const char* field : fields) {
    rules->push_back({Match::kName, field, Unit::kOwnUncertainty, 4.0 * std::sqrt(2.0),
                      "an average with its own standard error (batch means): 4 sqrt(2) of it, "
                      "two independent estimates' difference at 4 sigma",
                      When::kAveraged});
  }
}

// 1e-9 of the largest magnitude among a row's `sources`, for the fields `match` and
// `pattern` name.
ToleranceRule LargestOf(Match match, const std::string& pattern, std::vector<std::string> sources,
                        const std::string& reason) {
  ToleranceRule rule{match, pattern, Unit::kLargestOf, 1e-9, reason};
  rule.sources = std::move(sources);
  return rule;
}

// The Floquet multipliers of an orbit: `what` they are (the eigenvalues of one monodromy
// matrix, whose rounding is relative to its largest entry), and why their log moduli
// have the bound they have.
void AddFloquetRules(std::vector<ToleranceRule>* rules, const std::string& what,
                     const std::string& log_reason) {
  rules->push_back(LargestOf(Match::kName, "floquet_multipliers", {"floquet_multipliers"},
                             what + ", whose rounding is relative to its largest entry: 1e-9 "
                                    "of the largest modulus bounds each, the smaller included"));
  rules->push_back({Match::kName, "floquet_log_moduli", Unit::kLogModulus, 1e-9, log_reason});
}

// A trajectory that did not settle within max_periods (chaotic rattle, a long
// transient) has no orbit: what it reports is its last forcing period, one sample of a
// trajectory that any change of the solver moves elsewhere. Measured: the reverse idler
// of examples/gearbox/idle_5speed.json, started 1e-12 m away, had another strobe point
// (2.3e-05 against 3.6e-05 m) and another number of entries (6 against 7). Its outcome
// is compared; the statistics of such a trajectory are Lyapunov's (lyapunov).
// `instead`: what is compared in its place.
void AddUnsettledRules(std::vector<ToleranceRule>* rules, const std::string& instead) {
  const std::vector<ToleranceRule> settled = {
      {Match::kName, "outcome", Unit::kExact, 0.0, kDiscrete, When::kNotConverged},
      {Match::kName, "converged", Unit::kExact, 0.0, kDiscrete, When::kNotConverged},
      {Match::kAny, "", Unit::kNotCompared, 0.0,
       "the last forcing period of a trajectory that did not settle: one sample, which any "
       "change of the solver moves (runs started 1e-12 m apart differed in their contact "
       "entries); " + instead,
       When::kNotConverged},
  };
  rules->insert(rules->end(), settled.begin(), settled.end());
}

// The rules every steady orbit shares, in the order they are tried.
std::vector<ToleranceRule> SteadyRules() {
  std::vector<ToleranceRule> rules;
  AddAveragedRules(&rules, {"impact_rate_driving_hz", "impact_rate_driven_hz",
                            "impact_velocity_rms_m_s", "impact_energy_rate_w", "input_power_w",
                            "dissipated_power_w", "rattle_index"});
  AddUnsettledRules(&rules, "its averaged rattle metrics are compared above");
  for (const char* name : {"status", "outcome", "converged", "periods_to_converge",
                           "multiplicity", "stable", "grazing"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0, kDiscrete});
  }
  rules.push_back({Match::kPrefix, "entries_", Unit::kExact, 0.0, "contact counts: discrete"});
  rules.push_back({Match::kName, "grazing_margin_m", Unit::kHalfBacklash, 1e-9,
                   "a distance to |x| = b, zero at grazing: bounded in b like x, never relative "
                   "to a value that may be 0"});
  for (const char* prefix : {"x_", "strobe_x", "strobe_cycle_x"}) {
    rules.push_back({Match::kPrefix, prefix, Unit::kHalfBacklash, 1e-9,
                     "the reference data agree with an independent integrator to ~1e-11 b; "
                     "1e-9 b leaves room for another root finder and summation order, not for "
                     "a bug"});
  }
  for (const char* prefix : {"strobe_v", "strobe_cycle_v", "impact_velocities"}) {
    rules.push_back({Match::kPrefix, prefix, Unit::kBacklashNaturalFrequency, 1e-9,
                     "the x tolerance over the fastest time scale 1/w_n"});
  }
  for (const char* prefix : {"a_", "peak_"}) {
    rules.push_back({Match::kPrefix, prefix, Unit::kRelative, 1e-6,
                     "a = (F - k x) / m cancels ~4 digits near the switches"});
  }
  rules.push_back({Match::kPrefix, "fraction_", Unit::kAbsolute, 1e-9,
                   "time fractions in [0, 1], from switch times good to ~1e-12 of the period"});
  AddFloquetRules(&rules, "both are eigenvalues of one 2x2 monodromy",
                  "ln|mu_i| of a multiplier good to 1e-9 |mu_max| (above): 1e-9 relative in "
                  "the largest, also where ln|mu| = 0 at a fold; a multiplier far smaller "
                  "than the largest keeps few digits (its determinant cancels): measured, "
                  "ln|mu_2| = -31.07 beside |mu_1| = 0.48 moved by 2e-4 between runs started "
                  "1e-12 m apart");
  rules.push_back({Match::kPrefix, "impact_velocity_", Unit::kBacklashNaturalFrequency, 1e-9,
                   "contact-entry velocities (RMS, largest), bounded as impact_velocities_*"});
  AddEnergyRules(&rules);
  rules.push_back({Match::kAny, "", Unit::kRelative, 1e-9, kOtherNumbers});
  return rules;
}

// A coupled system's steady orbit (`steady --system`): the same discrete fields, then
// scales taken from the orbit itself, since a system's units are its user's. Each
// coordinate's and each clearance's object is compared field by field.
std::vector<ToleranceRule> SystemSteadyRules() {
  std::vector<ToleranceRule> rules;
  AddUnsettledRules(&rules, "the statistics of such a motion are lyapunov --system's");
  for (const char* name : {"outcome", "converged", "periods_to_converge", "multiplicity",
                           "stable", "grazing"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0, kDiscrete});
  }
  rules.push_back({Match::kPrefix, "entries_", Unit::kExact, 0.0, "contact counts: discrete"});
  for (const char* name : {"strobe_state", "strobe_cycle"}) {
    rules.push_back({Match::kName, name, Unit::kStrobeState, 1e-9,
                     "the exact engine converges to 1e-13 of the clearances' length scale, "
                     "the orbit's strobe point to that over 1 - |mu|; 1e-9 of the strobe "
                     "points' largest coordinate (for q) or rate (for q') leaves room for "
                     "another root finder and summation order, not for another orbit"});
  }
  rules.push_back({Match::kName, "grazing_margin", Unit::kStrobeDisplacement, 1e-9,
                   "a distance of a gap to its stop, zero at grazing: bounded in the orbit's "
                   "lengths like the strobe state, never relative to a value that may be 0"});
  AddFloquetRules(&rules, "the 2N multipliers are eigenvalues of one monodromy matrix",
                  "ln|mu_i| of a multiplier good to 1e-9 |mu_max| (above)");
  for (const char* name : {"max", "min", "rms", "fourier_amplitudes"}) {
    rules.push_back(LargestOf(Match::kName, name, {"max", "min"},
                              "a coordinate's extrema, RMS and order amplitudes are closed-form "
                              "values and integrals on the orbit's arcs: 1e-9 of the "
                              "coordinate's own largest excursion (an order far below it is "
                              "bounded in that scale, not relative to itself)"));
  }
  rules.push_back({Match::kPrefix, "contact_fraction_", Unit::kAbsolute, 1e-9,
                   "time fractions in [0, 1], from switch times good to a few ulps of the "
                   "period"});
  rules.push_back(LargestOf(Match::kPrefix, "impact_velocity_", {"impact_velocity_max"},
                            "a gap's rate at its entries, closed-form sums at roots good to a "
                            "few ulps of time: 1e-9 of the clearance's largest impact velocity"));
  rules.push_back(LargestOf(Match::kSuffix, "_power_w", {"input_power_w", "dissipated_power_w"},
                            "exact integrals over the orbit; input and dissipated power balance "
                            "on a periodic orbit, and a clearance's share is part of the "
                            "dissipation: 1e-9 of the input power (or of the value, if larger) "
                            "bounds each, also one that is 0"));
  rules.push_back({Match::kAny, "", Unit::kRelative, 1e-9, kOtherNumbers});
  return rules;
}

// A driveline's steady state. Averages over motion that does not repeat (the neutral
// rattle at idle) carry no error estimate yet, so only their outcome and length are
// compared. On an orbit: the discrete fields exactly, then each field of the contacts,
// bodies and powers in its own object's scales (a body's order line in its body's).
std::vector<ToleranceRule> DrivelineRules() {
  std::vector<ToleranceRule> rules;
  rules.push_back({Match::kName, "averaged_periods", Unit::kExact, 0.0, kDiscrete, When::kNotConverged});
  AddUnsettledRules(&rules, "a driveline's averages over it have no error estimate of their own "
                            "yet, so only outcome, converged and averaged_periods are compared");
  for (const char* name : {"outcome", "converged", "multiplicity", "averaged_periods", "stable",
                           "prescribed", "has_bearing"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0, kDiscrete});
  }
  rules.push_back({Match::kPrefix, "entries_", Unit::kExact, 0.0, "contact counts: discrete"});
  rules.push_back({Match::kPrefix, "contact_fraction_", Unit::kAbsolute, 1e-9,
                   "time fractions in [0, 1], from switch times good to a few ulps of the period"});
  rules.push_back(LargestOf(Match::kPrefix, "impact_velocity_", {"impact_velocity_max"},
                            "a contact's gap rate at its entries, closed-form sums at roots good to "
                            "a few ulps of time: 1e-9 of its largest impact velocity"));
  AddEnergyRules(&rules);  // impact energy rate, rattle index, and the powers below
  rules.push_back({Match::kName, "prescribed_mean_torque_nm", Unit::kRelative, 1e-9,
                   "the mean of the bodies' drags and loads through the ratios, at the orbit's "
                   "mean speeds: a short sum"});
  for (const char* name : {"relative_max_rad", "relative_min_rad", "relative_rms_rad"}) {
    rules.push_back(LargestOf(Match::kName, name, {"relative_max_rad", "relative_min_rad"},
                              "a body's relative angle's extrema and RMS (closed-form values and "
                              "integrals on the arcs): 1e-9 of its own largest excursion"));
  }
  rules.push_back(LargestOf(Match::kPrefix, "relative_speed_",
                            {"relative_speed_max_rad_s", "relative_speed_min_rad_s"},
                            "a body's relative speed's extrema and RMS: 1e-9 of its largest"));
  rules.push_back(LargestOf(Match::kPrefix, "bearing_", {"bearing_max_m", "bearing_min_m"},
                            "a bearing's displacement extrema and RMS: 1e-9 of its largest"));
  rules.push_back(LargestOf(Match::kName, "angle_rad", {"angle_rad", "relative_max_rad", "relative_min_rad"},
                            "an order of the absolute angle r_i Theta_k + Phi_k: the prescribed "
                            "part is exact, the relative one a Fourier integral good to round-off "
                            "of the body's excursion; 1e-9 of the larger of the two bounds it, "
                            "also an order far below the others"));
  rules.push_back(LargestOf(Match::kName, "speed_rad_s",
                            {"speed_rad_s", "relative_speed_max_rad_s", "relative_speed_min_rad_s"},
                            "an order's speed, k w times its angle: as angle_rad, in the body's "
                            "rates"));
  rules.push_back({Match::kAny, "", Unit::kRelative, 1e-9, kOtherNumbers});
  return rules;
}

// A gearbox's totals: counts, then sums over the converged gears of rates, energies and
// powers, each of one sign, so that the summands' relative bounds carry over.
std::vector<ToleranceRule> GearboxTotalRules() {
  std::vector<ToleranceRule> rules;
  for (const char* name : {"gears", "included", "converged"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0, kDiscrete});
  }
  // A gear that did not settle adds its last forcing period to the sums (measured on
  // examples/gearbox/idle_5speed.json, whose reverse idler does not settle, between runs
  // started 1e-12 m apart: the total impact energy rate moved by 1 %, the impact rate by
  // 1.6 %); its own case compares its outcome, the gears that settled theirs.
  AddAveragedRules(&rules, {"impact_rate_hz", "impact_energy_rate_w", "input_power_w",
                            "dissipated_power_w", "rattle_index"});
  rules.push_back({Match::kAny, "", Unit::kNotCompared, 0.0,
                   "a sum with the last forcing period of a gear that did not settle, which "
                   "any change of the solver moves (1 % of the impact energy rate between "
                   "runs started 1e-12 m apart); the gears that settled are compared in their "
                   "own cases",
                   When::kPartlyConverged});
  rules.push_back({Match::kName, "loudest_gear", Unit::kExact, 0.0, kDiscrete});
  AddEnergyRules(&rules);
  rules.push_back({Match::kAny, "", Unit::kRelative, 1e-9,
                   "a sum of per-gear values of one sign, each good to 1e-9 relative"});
  return rules;
}

// What a branch point has beyond its orbit: its place on the branch and its event.
std::vector<ToleranceRule> BranchHeadRules() {
  return {
      {Match::kName, "value", Unit::kParameterSpan, 1e-9,
       "an ordinary point is corrected until the scaled Newton step is below 1e-10 of the "
       "range (core/src/gear_pair_branch.h): 10 times that"},
      {Match::kName, "event", Unit::kExact, 0.0,
       "where the branch folds, doubles or grazes is its structure: an event at another "
       "point is a mismatch at both points"},
      {Match::kName, "doubled_branch_value", Unit::kParameterSpan, 1e-9,
       "where branch switching meets the period-2k branch, 1e-2 (scaled) along its tangent "
       "from the doubling: it moves with the doubling's located value, as `value`"},
      {Match::kName, "doubled_branch_start_x_m", Unit::kHalfBacklash, 1e-7,
       "the period-2k point 1e-2 b along the doubled branch's tangent from the doubling "
       "(core/src/branch_events.h): it moves about as much as the located doubling, 1e-5 b "
       "with the event widening"},
      {Match::kName, "doubled_branch_start_v_m_s", Unit::kBacklashNaturalFrequency, 1e-7,
       "as doubled_branch_start_x_m, over the time scale 1/w_n"},
  };
}

std::vector<ToleranceRule> BranchRules() {
  std::vector<ToleranceRule> rules = BranchHeadRules();
  for (const ToleranceRule& rule : SteadyRules()) rules.push_back(rule);
  return rules;
}

// A point of a system's sweep: its inputs and validity, then the orbit's rules.
std::vector<ToleranceRule> SystemSweepRules() {
  std::vector<ToleranceRule> rules;
  for (const char* name : {"value", "outer_value"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0,
                     "an input laid out by the server's plan, start + (stop - start) i / "
                     "(steps - 1): not a result"});
  }
  rules.push_back({Match::kName, "valid", Unit::kExact, 0.0, kDiscrete});
  for (const ToleranceRule& rule : SystemSteadyRules()) rules.push_back(rule);
  return rules;
}

std::vector<ToleranceRule> SystemBranchRules() {
  std::vector<ToleranceRule> rules = BranchHeadRules();
  rules.push_back({Match::kName, "doubled_branch_start", Unit::kStrobeState, 1e-7,
                   "the period-2k point 1e-2 (scaled) along the doubled branch's tangent from "
                   "the doubling: it moves about as much as the located doubling, 1e-7 of the "
                   "strobe points' largest q (q'), 1e-5 with the event widening"});
  for (const ToleranceRule& rule : SystemSteadyRules()) rules.push_back(rule);
  return rules;
}

// An attractor that does not repeat (verdict chaotic, quasi_periodic or not_settled) is
// compared by its statistics, averages over N = periods_averaged periods of one
// trajectory: any change of the solver moves that trajectory elsewhere on the attractor.
// Measured at 1 kHz (GSND, alpha 0.25 to 0.95), each run against 15 to 20 runs started
// 1e-12 m to 2e-11 m away: the exponents differed by up to 4.2 |lambda_1| / sqrt(N) (rms
// 1.9) at N = 10^4 and by up to 5.3 (rms 2.9) at N = 500, the contact fraction by up to
// 0.23 / sqrt(N); 3 exponent_uncertainty fell short of the difference in 2 of 6 cases.
void AddNotPeriodicRules(std::vector<ToleranceRule>* rules) {
  for (const char* name : {"exponents", "lyapunov_max"}) {
    ToleranceRule rule{Match::kName, name, Unit::kAveragedExponent, 3.0,
                       "a time average whose error falls like 1/sqrt(N): 10 |lambda_1| / "
                       "sqrt(N) is about twice the largest difference measured between runs "
                       "started 1e-12 m apart (docs/cli.md); 3 uncertainties, as in the "
                       "verdict's zero band, where the reference's own estimate is wider",
                       When::kNotPeriodic};
    rule.spread = 10.0;
    rules->push_back(rule);
  }
  rules->push_back({Match::kName, "exponent_uncertainty", Unit::kNotCompared, 0.0,
                    "half the difference of two half-averages: one draw of the spread, not a "
                    "result (at alpha 0.3 it ranged from 1 to 16 1/s over runs started "
                    "1e-12 m apart); the exponents' bound uses the reference's",
                    When::kNotPeriodic});
  for (const char* name : {"strobe_x_m", "strobe_v_m_s", "final_state_x_m", "final_state_v_m_s"}) {
    rules->push_back({Match::kName, name, Unit::kNotCompared, 0.0,
                      "a trajectory that does not repeat amplifies rounding by e^(lambda_1 t): "
                      "any change of the solver moves these points anywhere on the attractor; "
                      "its statistics (exponents, contact fraction) are compared instead",
                      When::kNotPeriodic});
  }
  rules->push_back({Match::kName, "contact_fraction", Unit::kAveragedFraction, 1.0,
                    "a time average over one trajectory: 1 / sqrt(N) is over 4 times the "
                    "largest difference measured between runs started 1e-12 m apart",
                    When::kNotPeriodic});
}

// A periodic attractor is one attracting orbit, which any nearby start reaches: runs
// started 1e-12 m apart gave exponents within 1e-14 relative and the same strobe points
// to 1e-18 m.
void AddPeriodicRules(std::vector<ToleranceRule>* rules) {
  for (const char* name : {"exponents", "lyapunov_max"}) {
    rules->push_back({Match::kName, name, Unit::kRelative, 1e-9,
                      "averages along one attracting orbit: runs started 1e-12 m apart agreed "
                      "to 1e-14 relative; 1e-9 as for any other number"});
  }
  ToleranceRule uncertainty{Match::kName, "exponent_uncertainty", Unit::kLargestOf, 1e-9,
                            "half the difference of two half-averages of the exponents: its "
                            "rounding is theirs, 1e-9 of their size"};
  uncertainty.sources = {"exponents"};
  rules->push_back(uncertainty);
  // Each coordinate's strobe points and the final state share one scale.
  const std::vector<std::vector<std::string>> coordinates = {{"strobe_x_m", "final_state_x_m"},
                                                             {"strobe_v_m_s", "final_state_v_m_s"}};
  for (const std::vector<std::string>& fields : coordinates) {
    for (const std::string& name : fields) {
      ToleranceRule rule{Match::kName, name, Unit::kLargestOf, 1e-9,
                         "1e-9 of the periodic attractor's own size, as 1e-9 b for a steady "
                         "orbit (a diagram row has no resolved model to take b from)"};
      rule.sources = fields;
      rules->push_back(rule);
    }
  }
  rules->push_back({Match::kName, "contact_fraction", Unit::kAbsolute, 1e-9,
                    "a time fraction of a periodic orbit, as fraction_* of a steady orbit"});
}

std::vector<ToleranceRule> AttractorRules() {
  std::vector<ToleranceRule> rules;
  for (const char* name : {"outcome", "verdict", "multiplicity", "periods_averaged", "valid",
                           "direction", "value_index"}) {
    rules.push_back({Match::kName, name, Unit::kExact, 0.0, kDiscrete});
  }
  rules.push_back({Match::kName, "value", Unit::kExact, 0.0,
                   "an input laid out by the server's plan, start + (stop - start) i / "
                   "(steps - 1): not a result"});
  AddNotPeriodicRules(&rules);  // first: they apply only where the verdict is not periodic
  AddPeriodicRules(&rules);
  rules.push_back({Match::kAny, "", Unit::kRelative, 1e-9, kOtherNumbers});
  return rules;
}

// A system's attractor: its states (final_state and strobe_states, 2N entries each) in
// the scales of its own states when it is periodic, not compared when it is not.
std::vector<ToleranceRule> SystemAttractorRules() {
  std::vector<ToleranceRule> rules;
  for (const char* name : {"final_state", "strobe_states"}) {
    rules.push_back({Match::kName, name, Unit::kNotCompared, 0.0,
                     "a trajectory that does not repeat amplifies rounding by e^(lambda_1 t): "
                     "any change of the solver moves these states anywhere on the attractor; "
                     "its exponents are compared instead",
                     When::kNotPeriodic});
    rules.push_back({Match::kName, name, Unit::kStrobeState, 1e-9,
                     "states of one attracting orbit, which any nearby start reaches: 1e-9 of "
                     "the states' largest coordinate (for q) or rate (for q'), as a steady "
                     "system's strobe state"});
  }
  for (const ToleranceRule& rule : AttractorRules()) rules.push_back(rule);
  return rules;
}

}  // namespace

const std::vector<ToleranceRule>& SteadyResultTolerances() {
  static const std::vector<ToleranceRule> rules = SteadyRules();
  return rules;
}

const std::vector<ToleranceRule>& SystemSteadyTolerances() {
  static const std::vector<ToleranceRule> rules = SystemSteadyRules();
  return rules;
}

const std::vector<ToleranceRule>& DrivelineTolerances() {
  static const std::vector<ToleranceRule> rules = DrivelineRules();
  return rules;
}

const std::vector<ToleranceRule>& BranchPointTolerances() {
  static const std::vector<ToleranceRule> rules = BranchRules();
  return rules;
}

const std::vector<ToleranceRule>& SystemSweepPointTolerances() {
  static const std::vector<ToleranceRule> rules = SystemSweepRules();
  return rules;
}

const std::vector<ToleranceRule>& SystemBranchPointTolerances() {
  static const std::vector<ToleranceRule> rules = SystemBranchRules();
  return rules;
}

const std::vector<ToleranceRule>& SystemAttractorTolerances() {
  static const std::vector<ToleranceRule> rules = SystemAttractorRules();
  return rules;
}

const EventWidening& BranchEventWidening() {
  static const EventWidening widening{
      100.0,
      "an event is located by regula falsi to 1e-6 of a step (a step is at most 0.05 of "
      "the range) rather than corrected to 1e-10: up to 5e-8 along the branch, so every "
      "numeric bound is 100 times wider at an event point (value: 1e-7 |B - A|, x: 1e-7 b)"};
  return widening;
}

const std::vector<ToleranceRule>& GearboxTotalTolerances() {
  static const std::vector<ToleranceRule> rules = GearboxTotalRules();
  return rules;
}

const std::vector<ToleranceRule>& AttractorTolerances() {
  static const std::vector<ToleranceRule> rules = AttractorRules();
  return rules;
}

}  // namespace gearrattle::cli
