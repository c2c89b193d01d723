// Reference files for `gearrattle check`. Three shapes are read:
//  1. {"cases": [{"name", "params", "expected", "tolerances"?}], "tolerances"?}: the
//     project's own format (tolerances in a case override the file's, which override the
//     defaults of comparison.h).
//  2. The reference data set (../shared/reference/public.json): cases with "params" and
//     "result" instead of "expected".
//  3. Output of the CLI itself: one `steady --json` object, an array of them, or the JSON
//     Lines of `sweep --json`, each carrying its "params"; every result key is expected.
#pragma once

#include <string>
#include <vector>

#include "../cli_json.h"

namespace gearrattle::cli {

struct ReferenceCase {
  std::string name;
  Json params;      // a params object (model_params_json.h)
  Json expected;    // field -> expected value (a subset of the steady --json keys)
  Json tolerances;  // field -> tolerance, possibly empty
};

// Throws UsageError when the file is unreadable, not JSON (nor JSON Lines), or has no case.
std::vector<ReferenceCase> LoadReferenceFile(const std::string& path);

}  // namespace gearrattle::cli
