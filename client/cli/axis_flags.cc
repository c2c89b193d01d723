#include "axis_flags.h"

#include <stdexcept>

#include "errors.h"
#include "gearrattle/v1/options.pb.h"
#include "number_parsing.h"
#include "result_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

v1::SweepParameter ParseSweepParameter(const std::string& name, const std::string& flag) {
  const google::protobuf::EnumDescriptor* type = v1::SweepParameter_descriptor();
  const InputField* input = InputSchema::Get().Find(name);
  std::string known;
  for (int i = 0; i < type->value_count(); ++i) {
    const google::protobuf::EnumValueDescriptor* value = type->value(i);
    if (value->number() == v1::SWEEP_PARAMETER_UNSPECIFIED) continue;
    const std::string& sets = value->options().GetExtension(v1::sets);
    if (Normalize(name) == EnumValueName(value) ||
        (input != nullptr && input->root == InputRoot::kModel && input->RelativePath() == sets)) {
      return static_cast<v1::SweepParameter>(value->number());
    }
    known += (known.empty() ? "" : ", ") + EnumValueName(value);
  }
  throw UsageError(flag + " = '" + name + "' is not a sweep parameter; one of: " + known);
}

const InputField& InputOf(v1::SweepParameter parameter) {
  const std::string& sets = v1::SweepParameter_descriptor()
                                ->FindValueByNumber(parameter)
                                ->options()
                                .GetExtension(v1::sets);
  const InputField* field = InputSchema::Get().FindByRequestPath("model." + sets);
  if (field == nullptr) throw std::logic_error("SweepParameter sets unknown input " + sets);
  return *field;
}

std::string ParameterName(v1::SweepParameter parameter) {
  return EnumValueName(v1::SweepParameter_descriptor()->FindValueByNumber(parameter));
}

std::string SystemAxisName(const v1::SweepAxis& axis) {
  return axis.system_parameter().empty() ? ParameterName(axis.parameter()) : axis.system_parameter();
}

bool IsSystemParameterPath(const std::string& name) {
  return name != "frequency_hz" && name != "excitation_scale";
}

void FillSystemAxis(const AxisFlags& axis, const std::string& flag_prefix, v1::SweepAxis* out) {
  if (!IsSystemParameterPath(axis.parameter)) {
    FillAxis(axis, flag_prefix, out);
    return;
  }
  AxisFlags values = axis;
  values.parameter = "frequency_hz";  // the values' flags checked as for any axis
  FillAxis(values, flag_prefix, out);
  out->clear_parameter();
  out->set_system_parameter(axis.parameter);
}

void FillAxis(const AxisFlags& axis, const std::string& flag_prefix, v1::SweepAxis* out) {
  const bool range = axis.from || axis.to || axis.steps;
  if (axis.values && range) {
    throw UsageError("--" + flag_prefix + "values conflicts with --" + flag_prefix + "from/--" +
                     flag_prefix + "to/--" + flag_prefix + "steps; give a list or a range");
  }
  out->set_parameter(ParseSweepParameter(axis.parameter, "--" + flag_prefix + "param"));
  if (axis.values) {
    for (double value : *axis.values) out->add_values(value);
    return;
  }
  if (!(axis.from && axis.to && axis.steps)) {
    throw UsageError("give --" + flag_prefix + "values a,b,c or all of --" + flag_prefix +
                     "from A --" + flag_prefix + "to B --" + flag_prefix + "steps N");
  }
  if (*axis.steps < 1) {
    throw UsageError("--" + flag_prefix + "steps = " + std::to_string(*axis.steps) +
                     " is outside the allowed range [1, server limit] (number of points)");
  }
  out->mutable_range()->set_start(*axis.from);
  out->mutable_range()->set_stop(*axis.to);
  out->mutable_range()->set_steps(static_cast<std::uint32_t>(*axis.steps));
}

void AddAxisFlags(CLI::App* command, AxisFlags* axis, const std::string& prefix,
                  const std::string& group) {
  command
      ->add_option("--" + prefix + "param", axis->parameter,
                   "parameter to vary, SI units as in the proto: load_ratio, mean_force_n, "
                   "frequency_hz, damping_ratio, half_backlash_m, ...")
      ->type_name("NAME")
      ->group(group);
  const std::string values_flag = "--" + prefix + "values";
  command
      ->add_option_function<std::string>(
          values_flag,
          [axis, values_flag](const std::string& text) {
            axis->values = ParseDoubleList(values_flag, text);
          },
          "the values, comma separated")
      ->type_name("A,B,...")
      ->group(group);
  const std::string from_flag = "--" + prefix + "from";
  command
      ->add_option_function<std::string>(
          from_flag,
          [axis, from_flag](const std::string& text) {
            axis->from = ParseFiniteDouble(from_flag, text);
          },
          "first value of a linear range")
      ->type_name("A")
      ->group(group);
  const std::string to_flag = "--" + prefix + "to";
  command
      ->add_option_function<std::string>(
          to_flag,
          [axis, to_flag](const std::string& text) { axis->to = ParseFiniteDouble(to_flag, text); },
          "last value of the range (included)")
      ->type_name("B")
      ->group(group);
  const std::string steps_flag = "--" + prefix + "steps";
  command
      ->add_option_function<std::string>(
          steps_flag,
          [axis, steps_flag](const std::string& text) { axis->steps = ParseInt(steps_flag, text); },
          "number of points of the range, both ends included")
      ->type_name("N")
      ->group(group);
}

}  // namespace gearrattle::cli
