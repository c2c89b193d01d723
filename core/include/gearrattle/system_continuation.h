// Numerical continuation of a branch of period-k orbits of a coupled system in one
// parameter, by pseudo-arclength, with the gear pair's tracer (core/src/branch_tracer.h:
// one algorithm for both engines): the fixed points of P^k(z; lambda) - z = 0 in
// (z, lambda), z the 2N strobe state, predicted along the tangent and corrected by
// Newton's method with the exact state Jacobian (the monodromy minus I) and the parameter
// derivative by central differences. Stable and unstable orbits alike; the events between
// two points are located along the step (regula falsi on the smooth tests, bisection on
// the arc sequence) and reported on a point of their own:
//   fold             the tangent's parameter component changes sign (a multiplier at +1)
//   period doubling  det(M + I) = prod (1 + mu_i) changes sign (a real mu through -1)
//   Neimark-Sacker   prod_{i<j} (mu_i mu_j - 1) changes sign and the located point has a
//                    complex pair on the unit circle
//   grazing          an element's contact entries per orbit change (a contact gained or
//                    lost: a non-smooth point, where the branch goes on)
// A period-2k branch that folds onto a period-k orbit is reported as that orbit's period
// doubling and traced on as period k; the last point lies on the interval's end.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "gearrattle/cancellation.h"
#include "gearrattle/continuation.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::core {

// What a system's sweep or branch varies: the forcing frequency, a factor on every
// harmonic amplitude, a clearance's stop, stiffness or damping, or one entry of the mass,
// stiffness or damping matrix (with its mirror, so the matrix stays symmetric).
struct SystemParameter {
  enum class Kind {
    kFrequencyHz,       // forcing.frequency_hz
    kExcitationScale,   // a factor on every harmonic amplitude (1: the system as given)
    kClearanceUpper,    // clearances[index].upper
    kClearanceLower,    // clearances[index].lower
    kClearanceStiffness,
    kClearanceDamping,
    kMass,              // mass[row][column] and mass[column][row]
    kStiffness,
    kDamping,
    // A coordinate's start (initial_state.q[index], .v[index]): a sweep's parameter only
    // (a basin of attraction is a 2-D sweep over two of them); the system is unchanged.
    kInitialQ,
    kInitialV,
  };
  Kind kind = Kind::kFrequencyHz;
  int index = 0;             // the clearance
  int row = 0, column = 0;   // the matrix entry

  static SystemParameter FrequencyHz() { return {}; }
  static SystemParameter ExcitationScale() { return {Kind::kExcitationScale}; }
  bool IsInitialState() const { return kind == Kind::kInitialQ || kind == Kind::kInitialV; }
  bool operator==(const SystemParameter&) const = default;
  // Whether two parameters set the same number: equal, or a matrix entry and its mirror
  // (SystemAt sets both).
  bool SetsSameAs(const SystemParameter& other) const {
    const bool matrix = kind == Kind::kMass || kind == Kind::kStiffness || kind == Kind::kDamping;
    return *this == other ||
           (matrix && kind == other.kind && row == other.column && column == other.row);
  }
};

// The parameter's path: "forcing.frequency_hz" (or "frequency_hz"), "excitation_scale",
// "clearances[I].upper|lower|stiffness|damping" with I the clearance's index or name,
// "mass|stiffness|damping[I][J]", "initial_state.q[I]" or "initial_state.v[I]" (I an index
// or a coordinate's name). Throws InvalidInputError naming `field` with the forms
// accepted, an index or name that is not in the system, or a stop its clearance lacks.
SystemParameter ParseSystemParameter(std::string_view path, const SystemModel& system,
                                     const std::string& field);
// The canonical path ("clearances[0].upper", "stiffness[0][1]", "frequency_hz").
std::string ToString(const SystemParameter& parameter);
// The parameter's value in the system (1 for the excitation scale, NaN for an initial
// state, which is the options').
double ValueIn(const SystemModel& system, const SystemParameter& parameter);

struct SystemContinuationSpec {
  SystemModel system;
  // The start: the steady state at `start` from steady.initial_q / initial_v (its k is the
  // branch's); steady.solver for every evaluation.
  SystemSteadyOptions steady;
  SystemParameter parameter;
  double start = 0.0;
  double stop = 0.0;
  int max_points = 200;
  // Arclength steps in the scaled space (q over the length scale, q' over it times the
  // fastest natural rate, lambda over |stop - start|).
  double initial_step = 0.01;
  double max_step = 0.05;
  double min_step = 1e-7;
  // "continuation.*" and the steady options' names.
  void CheckInto(ViolationCollector* violations) const;
};

struct SystemBranchPoint {
  std::size_t index = 0;
  double value = 0.0;
  // The orbit at this point: strobe_states (k of them), multiplicity, metrics, floquet;
  // periods_to_converge holds the corrector's iterations.
  SystemSteadyResult orbit;
  BranchEvent event = BranchEvent::kNone;
  // At a period doubling: the strobe state (2N, q then q') of a period-2k orbit found next
  // to it, at the parameter value doubled_branch_value (unset when none was found): where
  // a branch of the doubled orbits can be started.
  std::optional<std::vector<double>> doubled_branch_start;
  double doubled_branch_value = 0.0;
};

using SystemBranchCallback = std::function<void(const SystemBranchPoint&)>;

// The system at a parameter value (its validity is the caller's to check); an initial
// state leaves it as it is.
SystemModel SystemAt(const SystemModel& system, const SystemParameter& parameter, double value);
// The start at a parameter value: an initial state's entry set in `q` or `v` (made N
// zeros first when empty); any other parameter leaves both as they are.
void StartAt(const SystemParameter& parameter, double value, int coordinates,
             std::vector<double>* q, std::vector<double>* v);

// A periodic orbit of a system by shooting: Newton's method on P^k(z) - z = 0 from a
// guess, with the exact monodromy (the continuation's corrector at a fixed parameter),
// stable or not.
struct SystemShootingOptions {
  SolverOptions solver;
  std::vector<double> guess_q, guess_v;  // the strobe state at t = 0 (empty: zero)
  int multiplicity = 1;                  // k, in forcing periods
  int max_iterations = 12;
  // Converged when |P^k(z) - z| is below this in units of the length scale (q) and of
  // it times the fastest natural rate (q'): 1e-10, a thousand times the exact map's
  // accuracy.
  double tolerance = 1e-10;
  // "system.initial_state.*" (the guess), "system.solver.*", "options.*".
  void CheckInto(ViolationCollector* violations, int coordinates) const;
};

// Shooting for a period-k orbit from the guess: Newton's method on P^k(z) - z with whole
// steps (core/src/shooting.h, the gear pair's shooting with its other step rule). The
// orbit as a steady-state result: kConverged with periods_to_converge the Newton
// iterations, multiplicity the least period j dividing k at which the orbit repeats (to
// 1e3 times the tolerance), its j strobe states ending with the one found, the metrics
// and the multipliers; kNotConverged when Newton did not converge (message says so).
SystemSteadyResult FindSystemPeriodicOrbit(const SystemModel& system,
                                           const SystemShootingOptions& options,
                                           const CancellationToken* cancel = nullptr);

// Throws InvalidInputError naming every bad field of the spec: the system, the options,
// and an end ("continuation.start", "continuation.stop") where the system is not valid.
void ValidateSystemContinuation(const SystemContinuationSpec& spec);

// Throws InvalidInputError for a bad spec or system (ValidateSystemContinuation).
ContinuationSummary ContinueSystem(const SystemContinuationSpec& spec,
                                   const CancellationToken* cancel,
                                   const SystemBranchCallback& on_point);

}  // namespace gearrattle::core
