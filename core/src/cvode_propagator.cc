// Placeholder until the CVODE path lands.
#include <stdexcept>

#include "propagator.h"

namespace gearrattle::core::internal {

std::unique_ptr<Propagator> MakeCvodePropagator(const Model&, const CvodeOptions&) {
  throw std::logic_error("CVODE solver not implemented yet");
}

}  // namespace gearrattle::core::internal
