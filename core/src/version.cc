#include "gearrattle/version.h"

#include <sundials/sundials_config.h>

namespace gearrattle::core {

std::string_view SundialsVersion() { return SUNDIALS_VERSION; }

}  // namespace gearrattle::core
