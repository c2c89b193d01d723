// The default tolerances of each kind of result `check` compares, tried in order (the
// first rule that matches a field applies), each with the reason it is what it is. They
// are made for a re-run on another build or solver version of the same model: a re-run
// on the same server gives the same doubles (results are deterministic and mostly
// cached), so anything looser than "exact" is room for legitimate change, not noise.
// A reference file overrides any of them per field (tolerance.h).
#pragma once

#include <vector>

#include "tolerance.h"

namespace gearrattle::cli {

// A steady orbit: `steady`, each `sweep` line, `orbit`, each gear of a gearbox, and each
// point of a branch after the branch's own rules.
const std::vector<ToleranceRule>& SteadyResultTolerances();

// A coupled system's steady orbit (`steady --system`), a point of its branch (`continue
// --system`: the branch's own rules, then the orbit's) and its attractor (`lyapunov
// --system`).
const std::vector<ToleranceRule>& SystemSteadyTolerances();
const std::vector<ToleranceRule>& SystemBranchPointTolerances();
// A point of a system's sweep (`sweep --system`): its inputs exactly, then the orbit's.
const std::vector<ToleranceRule>& SystemSweepPointTolerances();
const std::vector<ToleranceRule>& SystemAttractorTolerances();

// A driveline's steady state (`driveline --json`): its discrete fields, then its
// `driveline` object's contacts, bodies and powers, each in its own scales.
const std::vector<ToleranceRule>& DrivelineTolerances();

// A branch point of `continue`: the parameter value and the doubled branch's start,
// then the orbit's fields as SteadyResultTolerances.
const std::vector<ToleranceRule>& BranchPointTolerances();

// Where a branch point is a located event, every numeric bound is this many times wider,
// for this reason.
struct EventWidening {
  double factor;
  const char* reason;
};
const EventWidening& BranchEventWidening();

// The "total": true line of a gearbox (each gear is a steady orbit).
const std::vector<ToleranceRule>& GearboxTotalTolerances();

// An attractor: `lyapunov` and each row of `bifurcation`.
const std::vector<ToleranceRule>& AttractorTolerances();

}  // namespace gearrattle::cli
