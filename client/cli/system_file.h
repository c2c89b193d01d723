// The system file of `--system FILE.json` (docs/systems.md, examples/systems/): a coupled
// system of N coordinates with clearance elements, read into a v1::SystemSpec.
//   {"coordinates": ["q1", "q2"],
//    "mass": [[1, 0], [0, 1]], "stiffness": [[...], ...], "damping": [[...], ...],
//    "clearances": [{"name": "stop", "direction": [1, 0], "upper": 1.0, "lower": -1.0,
//                    "stiffness": 100, "damping": 0}],
//    "forcing": {"frequency_hz": 0.12, "mean": [0, 0],
//                "harmonics": [{"order": 1, "amplitude": [0, 0.1], "phase_rad": [0, 1.57]}]},
//    "initial_state": {"q": [0, 0], "v": [0, 0]}}
// Only the shape is checked here (keys, types); every rule about values (sizes, symmetry,
// definiteness, stops) is the server's, which names the field.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// Throws UsageError naming `where` (the file) and the path of the offending key.
gearrattle::v1::SystemSpec SystemSpecFromJson(const Json& file, const std::string& where);

// The file of a spec: reading it back gives the same spec (solver settings excepted,
// which the command line carries).
Json SystemSpecToJson(const gearrattle::v1::SystemSpec& spec);

}  // namespace gearrattle::cli
