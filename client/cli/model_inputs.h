// ModelInputs: what the user asked for, before it becomes a proto ModelSpec and
// SteadyOptions: one entry per input given, from a flag or a JSON "params" key, each
// checked against its field's type as it arrives. Unset inputs stay unset in the request
// so that the server applies its documented default. Every rule about ranges is the
// server's (it answers INVALID_ARGUMENT naming the field, and the CLI names the flag).
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "input_schema.h"

namespace gearrattle::cli {

// One element of a repeated message input, its fields in order (see element_form).
using InputElement = std::vector<double>;
// An enum input: the number of the value chosen.
struct Choice {
  int number = 0;
};
// A value of the field's type: a number, a whole number, a choice or the elements of a
// repeated message.
using InputValue = std::variant<double, std::int64_t, Choice, std::vector<InputElement>>;

class ModelInputs {
 public:
  // Parses `text` for `field` (from the flag `given_as`; micrometres when the flag was
  // the field's micrometre twin). Throws UsageError naming the flag, the text and what
  // is allowed. A repeated field's flag may be given again: its elements add up.
  void SetFromText(const InputField& field, std::string_view text, bool micrometres,
                   const std::string& given_as);
  // The same for a JSON value (a number, a choice's name, a list of objects or lists).
  void SetFromJson(const InputField& field, const Json& value, bool micrometres,
                   const std::string& given_as);
  void Set(const InputField& field, InputValue value, const std::string& given_as);

  bool empty() const { return entries_.empty(); }

  // The request parts. Throws UsageError when two inputs are alternatives of one oneof
  // (a load ratio and a force amplitude, the forces and the torques) or one input is
  // given twice under different names.
  gearrattle::v1::ModelSpec ToModelSpec() const;
  gearrattle::v1::SteadyOptions ToSteadyOptions() const;
  gearrattle::v1::ShootingOptions ToShootingOptions() const;
  gearrattle::v1::LyapunovOptions ToLyapunovOptions() const;
  // The inputs of one options root, set in `options` (a message of that root's type).
  void FillOptions(InputRoot root, google::protobuf::Message* options) const { Fill(root, options); }

 private:
  struct Entry {
    const InputField* field;
    InputValue value;
    std::string given_as;  // "--mean-force", "case 'f50': params.mean_force"
  };
  void CheckConflicts() const;
  // The entries of `root` applied to `message`, after CheckConflicts.
  void Fill(InputRoot root, google::protobuf::Message* message) const;

  std::vector<Entry> entries_;
};

// Sets a number input (a whole number is rounded) in `root`, a ModelSpec or a
// SteadyOptions as the field's root says: how a sweep point's own inputs are written.
void SetInputNumber(const InputField& field, double value, google::protobuf::Message* root);

// Shorthands used by the commands.
inline gearrattle::v1::ModelSpec ToModelSpec(const ModelInputs& inputs) {
  return inputs.ToModelSpec();
}
inline gearrattle::v1::SteadyOptions ToSteadyOptions(const ModelInputs& inputs) {
  return inputs.ToSteadyOptions();
}

}  // namespace gearrattle::cli
