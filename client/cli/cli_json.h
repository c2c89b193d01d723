// The JSON type of the CLI: nlohmann's ordered_json, so objects print in the order they
// were built (status first, params last) instead of alphabetically. Doubles print in the
// shortest form that reads back to the same bits (nlohmann's to_chars), which is what
// "%.17g" is usually asked for: no precision lost.
#pragma once

#include <nlohmann/json.hpp>

namespace gearrattle::cli {
using Json = nlohmann::ordered_json;
}  // namespace gearrattle::cli
