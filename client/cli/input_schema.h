// The model inputs as the proto defines them: every field of ModelSpec (and of the
// messages inside it) and of the options messages (SteadyOptions, ShootingOptions,
// LyapunovOptions) that carries an (input) option
// (proto/gearrattle/v1/options.proto), read once through the descriptors. The CLI's
// model flags, the JSON "params" keys and the names in error messages all come from
// here, so a new input is an edit of the proto alone.
#pragma once

#include <google/protobuf/descriptor.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gearrattle::cli {

// Where an input lives: in the request's model or in one of the options messages (each
// request has one, at "options").
enum class InputRoot { kModel, kSteady, kShooting, kLyapunov };

struct InputField {
  InputRoot root = InputRoot::kModel;
  // From the root message down to the field itself.
  std::vector<const google::protobuf::FieldDescriptor*> path;
  std::string flag;                 // canonical, without dashes: "pinion-inertia"
  std::string key;                  // its JSON key: "pinion_inertia"
  std::vector<std::string> names;   // every accepted name, normalized (see Normalize)
  std::string micrometre_flag;      // a twin name in micrometres, if any
  std::string unit;
  std::string help;
  std::string element_form;         // for repeated messages: "A:B:C"

  const google::protobuf::FieldDescriptor* field() const { return path.back(); }
  // The proto path in a request: "model.gear_pair.damping_ratio", "options.max_periods".
  std::string RequestPath() const;
  // The path relative to the root: "gear_pair.damping_ratio".
  std::string RelativePath() const;
  // For enum fields: the choices by name ("nonlinear", "linear"), without UNSPECIFIED.
  std::vector<std::string> Choices() const;
};

// The options root whose inputs a message type holds (SteadyOptions: kSteady), or nullopt
// for a message that is no options message of the schema.
std::optional<InputRoot> OptionsRootOf(const google::protobuf::Descriptor* type);

// Names compare without regard to case or to '-' against '_': "Half-Backlash-um" ->
// "half_backlash_um".
std::string Normalize(std::string_view name);

// The enum value a user's name selects (its name without the type's prefix, lower case,
// or one of its (choice) aliases), or nullptr.
const google::protobuf::EnumValueDescriptor* FindChoice(const google::protobuf::EnumDescriptor* type,
                                                         std::string_view name);
// The name a value prints as: "nonlinear" for DAMPING_LAW_NONLINEAR.
std::string ChoiceName(const google::protobuf::EnumValueDescriptor* value);

class InputSchema {
 public:
  // ModelSpec and the options messages, built on first use. Names are unique within the
  // model and any one options message (the fields a command offers); two options
  // messages may share one (max_multiplicity, samples_per_period), with the same flag.
  static const InputSchema& Get();

  const std::vector<InputField>& fields() const { return fields_; }
  // The model or steady-state field a name (flag, key, alias, proto field name) stands
  // for, or nullptr. With `micrometres`, set when the name was the field's micrometre
  // twin.
  const InputField* Find(std::string_view name, bool* micrometres = nullptr) const;
  // The same among the model's fields and those of one options message (`options_root`),
  // as a request of that options message sees them.
  const InputField* Find(std::string_view name, InputRoot options_root, bool* micrometres) const;
  // The field at a request path ("model.loading.forces.load_ratio"), or nullptr.
  const InputField* FindByRequestPath(std::string_view path) const;

 private:
  InputSchema();
  void Collect(InputRoot root, const google::protobuf::Descriptor* message,
               std::vector<const google::protobuf::FieldDescriptor*>* prefix);

  std::vector<InputField> fields_;
};

}  // namespace gearrattle::cli
