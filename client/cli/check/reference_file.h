// Reference files for `gearrattle check` (and the input of `gearrattle pin`). Read:
//  1. {"cases": [{"name", "kind"?, "params", "expected", "tolerances"?}], "tolerances"?,
//     "pinned"?}: the project's own format, which `pin` writes. "kind" defaults to
//     "steady"; for a kind with rows (a branch, a diagram, a gearbox) "expected" is the
//     list of rows. Tolerances in a case override the file's,
//     which override the kind's defaults. "pinned" holds the server versions a pin ran
//     on (pinned_versions.h).
//  2. The reference data set (tests/data/public_reference.json): cases with "params" and
//     "result" instead of "expected".
//  3. Output of the CLI itself: one printed object (`steady`, `orbit`, `lyapunov
//     --json`), an array of them, or JSON Lines (`sweep`, `continue`, `bifurcation
//     --json`), each carrying its "params". Every result key is expected. A sweep line
//     is a case of its own; consecutive lines of a kind with rows that belong together
//     are one case (a branch or a diagram: the lines sharing one params object; a
//     gearbox: the lines up to its total).
// A case with nothing to compare is an error, unless `requests_allowed` (for pin: a
// case may then be a request alone, {"name", "kind", "params"}).
#pragma once

#include <string>
#include <vector>

#include "../cli_json.h"
#include "result_kind.h"

namespace gearrattle::cli {

struct ReferenceCase {
  std::string name;
  const ResultKind* kind = nullptr;
  Json params;          // the request (params_json.h)
  Json expected;        // field -> value; for a kind with rows, a list of such objects; null:
                        // none (a request, read by pin only)
  Json tolerances;      // field -> tolerance: the file's, then the case's own over them
  Json own_tolerances;  // the case's own, as written (pin keeps them)
};

struct ReferenceFile {
  std::vector<ReferenceCase> cases;
  Json pinned;      // the "pinned" object, or null
  Json tolerances;  // the file's own, or an empty object
};

// Throws UsageError when the file is unreadable, not JSON (nor JSON Lines), malformed,
// or has no case.
ReferenceFile LoadReferenceFile(const std::string& path, bool requests_allowed = false);

}  // namespace gearrattle::cli
