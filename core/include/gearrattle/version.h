#pragma once

#include <string_view>

namespace gearrattle::core {

// Bumped whenever a change can alter any numerical result (it enters cache keys).
// Solvers 2: CVODE's variational equations left its error test (its steps, and so its
// results, moved within its tolerances), and the exact solver's orbit became the period
// walked from x_(n-1) (its orbit results moved at rounding).
inline constexpr std::string_view kModelVersion = "gearrattle-model-1";
inline constexpr std::string_view kSolverVersion = "gearrattle-solvers-2";
// The system engine's own, in every system key: 2 when its scan stopped halving pieces
// below the arithmetic's resolution and its shooting began to report the least period
// (the gear pair's results did not move, so its keys stay); 3 when a system's result
// gained its coordinates' complex Fourier coefficients and velocity RMS (a cached value
// without them would answer a driveline wrongly); 4 when it gained its coordinates' rate
// extrema (the same reason).
inline constexpr std::string_view kSystemEngineVersion = "gearrattle-system-engine-4";
std::string_view SundialsVersion();

}  // namespace gearrattle::core
