#include "model_flags.h"

#include <string>
#include <vector>

#include "gearrattle/v1/options.pb.h"

namespace gearrattle::cli {
namespace {

constexpr const char* kModelGroup =
    "Model (unset flags take the server's defaults: `gearrattle describe` lists them)";
constexpr const char* kSteadyGroup = "Steady state";

std::string Dashed(std::string name) {
  for (char& c : name) {
    if (c == '_') c = '-';
  }
  return "--" + name;
}

std::string HelpOf(const InputField& field) {
  std::string help = field.help;
  if (!field.unit.empty()) help += " (" + field.unit + ")";
  const std::vector<std::string> choices = field.Choices();
  if (!choices.empty()) {
    help += ": ";
    for (std::size_t i = 0; i < choices.size(); ++i) help += (i > 0 ? " | " : "") + choices[i];
  }
  if (!field.element_form.empty()) help += "; " + field.element_form + ", repeatable";
  return help;
}

std::string TypeName(const InputField& field) {
  if (!field.element_form.empty()) return field.element_form;
  switch (field.field()->cpp_type()) {
    case google::protobuf::FieldDescriptor::CPPTYPE_ENUM: return "NAME";
    case google::protobuf::FieldDescriptor::CPPTYPE_INT32: return "N";
    default: return "X";
  }
}

// One option for the field's flag and its aliases, and one for its micrometre twin.
void AddInputFlags(CLI::App* command, const InputField& field, ModelInputs* inputs,
                   const char* group) {
  std::string names = Dashed(field.flag);
  const auto& aliases = field.field()->options().GetExtension(gearrattle::v1::input).aliases();
  for (const std::string& alias : aliases) names += "," + Dashed(alias);
  const std::string flag = Dashed(field.flag);
  auto set = [&field, inputs](const std::string& given_as, bool micrometres) {
    return [&field, inputs, given_as, micrometres](const std::vector<std::string>& texts) {
      for (const std::string& text : texts) inputs->SetFromText(field, text, micrometres, given_as);
    };
  };
  CLI::Option* option =
      command->add_option_function<std::vector<std::string>>(names, set(flag, false), HelpOf(field))
          ->type_name(TypeName(field))
          ->group(group);
  // Only a list of elements may be given again; anything else once.
  if (field.element_form.empty()) {
    option->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  } else {
    option->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  if (!field.micrometre_flag.empty()) {
    const std::string micro = Dashed(field.micrometre_flag);
    command->add_option_function<std::vector<std::string>>(micro, set(micro, true),
                                                           "the same in micrometres (um)")
        ->type_name("X")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::Throw)
        ->group(group);
  }
}

void AddFlags(CLI::App* command, ModelInputs* inputs, InputRoot root, const char* group) {
  for (const InputField& field : InputSchema::Get().fields()) {
    if (field.root == root) AddInputFlags(command, field, inputs, group);
  }
}

}  // namespace

void AddModelFlags(CLI::App* command, ModelInputs* inputs) {
  AddFlags(command, inputs, InputRoot::kModel, kModelGroup);
}

void AddSteadyFlags(CLI::App* command, ModelInputs* inputs) {
  AddFlags(command, inputs, InputRoot::kSteady, kSteadyGroup);
}

void AddShootingFlags(CLI::App* command, ModelInputs* inputs) {
  AddFlags(command, inputs, InputRoot::kShooting, "Shooting (the guess is --x0/--v0)");
}

void AddLyapunovFlags(CLI::App* command, ModelInputs* inputs) {
  AddFlags(command, inputs, InputRoot::kLyapunov, "Attractor (after the transient)");
}

}  // namespace gearrattle::cli
