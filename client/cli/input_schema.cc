#include "input_schema.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "gearrattle/v1/gearrattle.pb.h"
#include "gearrattle/v1/options.pb.h"

namespace gearrattle::cli {
namespace gp = google::protobuf;
namespace v1 = gearrattle::v1;
namespace {

// DampingLaw -> "DAMPING_LAW_": the prefix of the type's value names.
std::string EnumPrefix(const gp::EnumDescriptor* type) {
  std::string prefix;
  for (const char c : type->name()) {
    if (std::isupper(static_cast<unsigned char>(c)) && !prefix.empty()) prefix += '_';
    prefix += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return prefix + "_";
}

// The options messages of the requests, each the root of its inputs.
struct OptionsMessage {
  InputRoot root;
  const gp::Descriptor* (*type)();
};
constexpr OptionsMessage kOptionsMessages[] = {
    {InputRoot::kSteady, &v1::SteadyOptions::descriptor},
    {InputRoot::kShooting, &v1::ShootingOptions::descriptor},
    {InputRoot::kLyapunov, &v1::LyapunovOptions::descriptor},
};

std::string Joined(const std::vector<const gp::FieldDescriptor*>& path) {
  std::string text;
  for (const gp::FieldDescriptor* f : path) text += (text.empty() ? "" : ".") + f->name();
  return text;
}

}  // namespace

std::string Normalize(std::string_view name) {
  std::string normal;
  normal.reserve(name.size());
  for (char c : name) {
    if (c == '-') c = '_';
    normal += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return normal;
}

std::string ChoiceName(const gp::EnumValueDescriptor* value) {
  const std::string prefix = EnumPrefix(value->type());
  std::string_view name = value->name();
  if (name.starts_with(prefix)) name.remove_prefix(prefix.size());
  return Normalize(name);
}

const gp::EnumValueDescriptor* FindChoice(const gp::EnumDescriptor* type, std::string_view name) {
  const std::string wanted = Normalize(name);
  for (int i = 0; i < type->value_count(); ++i) {
    const gp::EnumValueDescriptor* value = type->value(i);
    if (value->number() == 0) continue;  // UNSPECIFIED: the server's default, not a choice
    if (ChoiceName(value) == wanted) return value;
    for (const std::string& alias : value->options().GetExtension(v1::choice).aliases()) {
      if (Normalize(alias) == wanted) return value;
    }
  }
  return nullptr;
}

std::string InputField::RequestPath() const {
  return std::string(root == InputRoot::kModel ? "model." : "options.") + RelativePath();
}

std::string InputField::RelativePath() const { return Joined(path); }

std::vector<std::string> InputField::Choices() const {
  std::vector<std::string> choices;
  if (field()->enum_type() == nullptr) return choices;
  for (int i = 0; i < field()->enum_type()->value_count(); ++i) {
    const gp::EnumValueDescriptor* value = field()->enum_type()->value(i);
    if (value->number() != 0) choices.push_back(ChoiceName(value));
  }
  return choices;
}

const InputSchema& InputSchema::Get() {
  static const InputSchema schema;
  return schema;
}

InputSchema::InputSchema() {
  std::vector<const gp::FieldDescriptor*> prefix;
  Collect(InputRoot::kModel, v1::ModelSpec::descriptor(), &prefix);
  for (const OptionsMessage& options : kOptionsMessages) {
    Collect(options.root, options.type(), &prefix);
  }
  // One namespace per command (the model and one options message): a name that stood
  // for two fields would make flags ambiguous. The proto is ours, so this is a
  // programming error, caught by the first run of any test.
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    for (std::size_t j = i + 1; j < fields_.size(); ++j) {
      const InputRoot a = fields_[i].root, b = fields_[j].root;
      if (a != b && a != InputRoot::kModel && b != InputRoot::kModel) continue;
      for (const std::string& name : fields_[i].names) {
        if (std::find(fields_[j].names.begin(), fields_[j].names.end(), name) !=
            fields_[j].names.end()) {
          throw std::logic_error("input name '" + name + "' is used by " +
                                 fields_[i].RequestPath() + " and " + fields_[j].RequestPath());
        }
      }
    }
  }
}

void InputSchema::Collect(InputRoot root, const gp::Descriptor* message,
                          std::vector<const gp::FieldDescriptor*>* prefix) {
  for (int i = 0; i < message->field_count(); ++i) {
    const gp::FieldDescriptor* f = message->field(i);
    prefix->push_back(f);
    if (f->options().HasExtension(v1::input)) {
      const v1::InputOptions& options = f->options().GetExtension(v1::input);
      InputField field;
      field.root = root;
      field.path = *prefix;
      field.flag = options.flag().empty() ? Normalize(f->name()) : Normalize(options.flag());
      std::replace(field.flag.begin(), field.flag.end(), '_', '-');
      field.key = Normalize(field.flag);
      field.names = {field.key, Normalize(f->name())};
      for (const std::string& alias : options.aliases()) field.names.push_back(Normalize(alias));
      if (!options.micrometre_flag().empty()) {
        field.micrometre_flag = options.micrometre_flag();
        field.names.push_back(Normalize(options.micrometre_flag()));
      }
      std::sort(field.names.begin(), field.names.end());
      field.names.erase(std::unique(field.names.begin(), field.names.end()), field.names.end());
      field.unit = options.unit();
      field.help = options.help();
      field.element_form = options.element_form();
      fields_.push_back(std::move(field));
    } else if (f->type() == gp::FieldDescriptor::TYPE_MESSAGE && !f->is_repeated()) {
      Collect(root, f->message_type(), prefix);
    }
    prefix->pop_back();
  }
}

std::optional<InputRoot> OptionsRootOf(const gp::Descriptor* type) {
  for (const OptionsMessage& options : kOptionsMessages) {
    if (options.type() == type) return options.root;
  }
  return std::nullopt;
}

const InputField* InputSchema::Find(std::string_view name, bool* micrometres) const {
  return Find(name, InputRoot::kSteady, micrometres);
}

const InputField* InputSchema::Find(std::string_view name, InputRoot options_root,
                                    bool* micrometres) const {
  const std::string wanted = Normalize(name);
  for (const InputField& field : fields_) {
    if (field.root != InputRoot::kModel && field.root != options_root) continue;
    if (std::find(field.names.begin(), field.names.end(), wanted) == field.names.end()) continue;
    if (micrometres != nullptr) {
      *micrometres = !field.micrometre_flag.empty() && Normalize(field.micrometre_flag) == wanted;
    }
    return &field;
  }
  return nullptr;
}

const InputField* InputSchema::FindByRequestPath(std::string_view path) const {
  for (const InputField& field : fields_) {
    if (field.RequestPath() == path) return &field;
  }
  return nullptr;
}

}  // namespace gearrattle::cli
