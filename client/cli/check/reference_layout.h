// How `gearrattle pin` lays out a reference file: JSON, one line per case key and one
// per expected row (a branch point, a diagram row, a gear), each line compact. A
// re-pinned reference then diffs by row: review sees which points moved, and how.
#pragma once

#include <string>

#include "../cli_json.h"

namespace gearrattle::cli {

// `document` is {"pinned": {...}, "tolerances"?: {...}, "cases": [{...}, ...]}.
std::string ReferenceLayout(const Json& document);

}  // namespace gearrattle::cli
