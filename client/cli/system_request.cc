#include "system_request.h"

#include "errors.h"
#include "json_file.h"
#include "system_file.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

v1::SystemSpec SystemSpecFromCommandLine(const std::string& path, const ModelInputs& inputs) {
  v1::SystemSpec spec = SystemSpecFromJson(ReadJsonFile(path, "--system"), "--system " + path);
  v1::ModelSpec model = ToModelSpec(inputs);
  if (model.loading().has_frequency_hz()) {
    spec.mutable_forcing()->set_frequency_hz(model.loading().frequency_hz());
  }
  *spec.mutable_solver() = model.solver();
  model.mutable_loading()->clear_frequency_hz();
  if (model.loading().ByteSizeLong() == 0) model.clear_loading();
  model.clear_solver();
  if (model.ByteSizeLong() != 0) {
    throw UsageError("--system " + path +
                     ": only --frequency-hz and the solver flags (--solver, --rtol, --atol-m) "
                     "apply to a system; the gear-pair inputs " + model.ShortDebugString() +
                     " do not");
  }
  return spec;
}

}  // namespace gearrattle::cli
