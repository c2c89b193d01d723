#pragma once

#include <string_view>

namespace gearrattle::core {

// Bumped whenever a change can alter any numerical result (it enters cache keys).
inline constexpr std::string_view kModelVersion = "gearrattle-model-1";
inline constexpr std::string_view kSolverVersion = "gearrattle-solvers-1";
std::string_view SundialsVersion();

}  // namespace gearrattle::core
