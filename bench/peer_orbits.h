// `gearrattle-bench --peer-orbits=PATH`: writes, for the six paper cases and both
// solvers, x on the grid t_j = j T / N of the steady period (t from the strobe point),
// as JSON for bench/peers/run_peers.py to compare the peers against.
#pragma once

#include <string>

namespace gearrattle::core::bench {

// Returns a process exit code (0 on success); N = samples_per_period.
int WritePeerOrbits(const std::string& path, int samples_per_period);

}  // namespace gearrattle::core::bench
