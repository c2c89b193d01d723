// Internal: the validation every gear-pair computation starts with: the model's rules,
// then every violation of its options (any options type with CheckInto(ViolationCollector*)),
// thrown together as one InvalidInputError.
#pragma once

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"

namespace gearrattle::core::internal {

template <typename Options>
void ValidateRun(const Model& model, const Options& options) {
  ValidateModel(model);
  ViolationCollector violations;
  options.CheckInto(&violations);
  violations.ThrowIfAny();
}

}  // namespace gearrattle::core::internal
