// Internal: the rules of a clutch damper's side (driveline.h): knees from 0 and
// increasing, stages that stiffen outwards, and damping that grows only with a spring.
#pragma once

#include <string>
#include <vector>

#include "gearrattle/driveline.h"
#include "gearrattle/input_error.h"

namespace gearrattle::core::internal {

// Records every violation of the stages under `field` ("...drive_stages[1].knee_rad").
void CheckClutchStages(const std::string& field, const std::vector<ClutchStage>& stages,
                       ViolationCollector* v);

}  // namespace gearrattle::core::internal
