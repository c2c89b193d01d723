#include "model_inputs.h"

#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "errors.h"
#include "number_parsing.h"

namespace gearrattle::cli {
namespace gp = google::protobuf;
namespace v1 = gearrattle::v1;
namespace {

using FieldType = gp::FieldDescriptor::CppType;

bool IsElementList(const InputField& field) {
  return field.field()->is_repeated() && field.field()->cpp_type() == FieldType::CPPTYPE_MESSAGE;
}

std::string ChoiceList(const InputField& field) {
  std::string list;
  for (const std::string& choice : field.Choices()) list += (list.empty() ? "" : ", ") + choice;
  return list;
}

Choice ParseChoice(const InputField& field, std::string_view text, const std::string& given_as) {
  const gp::EnumValueDescriptor* value = FindChoice(field.field()->enum_type(), text);
  if (value == nullptr) {
    throw UsageError(given_as + " = '" + std::string(text) + "' is not one of: " +
                     ChoiceList(field));
  }
  return {value->number()};
}

std::int64_t CheckedInt32(double value, const std::string& given_as, const std::string& shown) {
  if (!(value == std::floor(value) && std::abs(value) <= std::numeric_limits<int>::max())) {
    throw UsageError(given_as + " = " + shown + " is not a whole number");
  }
  return static_cast<std::int64_t>(value);
}

// "2:50:0.5" -> {2, 50, 0.5}, with as many parts as the element has fields.
InputElement ParseElement(const InputField& field, std::string_view text,
                          const std::string& given_as) {
  const gp::Descriptor* element = field.field()->message_type();
  InputElement parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t colon = text.find(':', begin);
    parts.push_back(ParseFiniteDouble(given_as, text.substr(begin, colon - begin)));
    if (colon == std::string_view::npos) break;
    begin = colon + 1;
  }
  if (static_cast<int>(parts.size()) != element->field_count()) {
    throw UsageError(given_as + " = '" + std::string(text) + "' must have the form " +
                     field.element_form);
  }
  return parts;
}

void SetLeaf(gp::Message* message, const gp::FieldDescriptor* f, const InputValue& value) {
  const gp::Reflection* r = message->GetReflection();
  switch (f->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE: r->SetDouble(message, f, std::get<double>(value)); break;
    case FieldType::CPPTYPE_INT32:
      r->SetInt32(message, f, static_cast<std::int32_t>(std::get<std::int64_t>(value)));
      break;
    case FieldType::CPPTYPE_ENUM: r->SetEnumValue(message, f, std::get<Choice>(value).number); break;
    case FieldType::CPPTYPE_MESSAGE:
      for (const InputElement& parts : std::get<std::vector<InputElement>>(value)) {
        gp::Message* element = r->AddMessage(message, f);
        const gp::Descriptor* type = element->GetDescriptor();
        for (int i = 0; i < type->field_count(); ++i) {
          const gp::FieldDescriptor* part = type->field(i);
          if (part->cpp_type() == FieldType::CPPTYPE_DOUBLE) {
            element->GetReflection()->SetDouble(element, part, parts[i]);
          } else {
            element->GetReflection()->SetInt32(element, part, static_cast<std::int32_t>(parts[i]));
          }
        }
      }
      break;
    default: break;  // the proto has no other kind of input
  }
}

void Apply(const InputField& field, const InputValue& value, gp::Message* root) {
  gp::Message* message = root;
  for (std::size_t i = 0; i + 1 < field.path.size(); ++i) {
    message = message->GetReflection()->MutableMessage(message, field.path[i]);
  }
  SetLeaf(message, field.field(), value);
}

}  // namespace

void SetInputNumber(const InputField& field, double value, gp::Message* root) {
  if (field.field()->cpp_type() == FieldType::CPPTYPE_INT32) {
    Apply(field, static_cast<std::int64_t>(std::llround(value)), root);
  } else {
    Apply(field, value, root);
  }
}

void ModelInputs::SetFromText(const InputField& field, std::string_view text, bool micrometres,
                              const std::string& given_as) {
  switch (field.field()->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE: {
      // Micrometres are divided by 1e6: one rounding (times 1e-6 would round twice).
      const double number = ParseFiniteDouble(given_as, text);
      Set(field, micrometres ? number / 1e6 : number, given_as);
      return;
    }
    case FieldType::CPPTYPE_INT32:
      Set(field, static_cast<std::int64_t>(ParseInt(given_as, text)), given_as);
      return;
    case FieldType::CPPTYPE_ENUM: Set(field, ParseChoice(field, text, given_as), given_as); return;
    case FieldType::CPPTYPE_MESSAGE:
      Set(field, std::vector<InputElement>{ParseElement(field, text, given_as)}, given_as);
      return;
    default: throw UsageError(given_as + ": an input of a kind this client cannot set");
  }
}

void ModelInputs::SetFromJson(const InputField& field, const Json& value, bool micrometres,
                              const std::string& given_as) {
  switch (field.field()->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE:
      if (!value.is_number()) throw UsageError(given_as + " must be a number, got " + value.dump());
      Set(field, value.get<double>() / (micrometres ? 1e6 : 1.0), given_as);
      return;
    case FieldType::CPPTYPE_INT32:
      if (!value.is_number()) {
        throw UsageError(given_as + " must be a whole number, got " + value.dump());
      }
      Set(field, CheckedInt32(value.get<double>(), given_as, value.dump()), given_as);
      return;
    case FieldType::CPPTYPE_ENUM:
      if (!value.is_string()) throw UsageError(given_as + " must be a string, got " + value.dump());
      Set(field, ParseChoice(field, value.get<std::string>(), given_as), given_as);
      return;
    case FieldType::CPPTYPE_MESSAGE: {
      // A list of elements, each an object keyed by the element's field names, a list
      // of its values in field order, or the flag's text ("2:300:0.5").
      if (!value.is_array()) throw UsageError(given_as + " must be a list, got " + value.dump());
      const gp::Descriptor* type = field.field()->message_type();
      std::vector<InputElement> elements;
      for (const Json& item : value) {
        if (item.is_string()) {
          elements.push_back(ParseElement(field, item.get<std::string>(), given_as));
          continue;
        }
        InputElement parts;
        for (int i = 0; i < type->field_count(); ++i) {
          const Json* part = item.is_object() && item.contains(type->field(i)->name())
                                 ? &item[type->field(i)->name()]
                             : item.is_array() && static_cast<int>(item.size()) > i ? &item[i]
                                                                                    : nullptr;
          if (part == nullptr || !part->is_number()) {
            throw UsageError(given_as + ": each element needs " + field.element_form +
                             " (as text, a list or an object), got " + item.dump());
          }
          parts.push_back(part->get<double>());
        }
        elements.push_back(std::move(parts));
      }
      Set(field, std::move(elements), given_as);
      return;
    }
    default: throw UsageError(given_as + ": an input of a kind this client cannot set");
  }
}

void ModelInputs::Set(const InputField& field, InputValue value, const std::string& given_as) {
  entries_.push_back({&field, std::move(value), given_as});
}

void ModelInputs::CheckConflicts() const {
  // For each oneof on the way to a field (keyed by where it sits), the first entry that
  // chose one of its members; and for each field, the first entry that set it.
  std::map<std::string, const Entry*> oneof_choice;
  std::map<const InputField*, const Entry*> first_setter;
  for (const Entry& entry : entries_) {
    const auto [setter, inserted] = first_setter.emplace(entry.field, &entry);
    if (!inserted && !IsElementList(*entry.field) && setter->second->given_as != entry.given_as) {
      throw UsageError(entry.given_as + " and " + setter->second->given_as +
                       " set the same input (" + entry.field->RequestPath() + "); give one");
    }
    std::string where = entry.field->root == InputRoot::kModel ? "model" : "options";
    for (const gp::FieldDescriptor* f : entry.field->path) {
      if (const gp::OneofDescriptor* oneof = f->containing_oneof()) {
        const auto [chosen, first] = oneof_choice.emplace(where + "/" + oneof->name(), &entry);
        const gp::FieldDescriptor* other =
            chosen->second->field->path[std::count(where.begin(), where.end(), '.')];
        if (!first && other != f) {
          throw UsageError("conflicting inputs: " + entry.given_as + " and " +
                           chosen->second->given_as + " are alternatives (" + where + "." +
                           oneof->name() + ": " + other->name() + " or " + f->name() +
                           "); give one or the other");
        }
      }
      where += "." + f->name();
    }
  }
}

void ModelInputs::Fill(InputRoot root, gp::Message* message) const {
  CheckConflicts();
  for (const Entry& entry : entries_) {
    if (entry.field->root == root) Apply(*entry.field, entry.value, message);
  }
}

v1::ModelSpec ModelInputs::ToModelSpec() const {
  v1::ModelSpec spec;
  Fill(InputRoot::kModel, &spec);
  return spec;
}

v1::SteadyOptions ModelInputs::ToSteadyOptions() const {
  v1::SteadyOptions options;
  Fill(InputRoot::kSteady, &options);
  return options;
}

v1::ShootingOptions ModelInputs::ToShootingOptions() const {
  v1::ShootingOptions options;
  Fill(InputRoot::kShooting, &options);
  return options;
}

v1::LyapunovOptions ModelInputs::ToLyapunovOptions() const {
  v1::LyapunovOptions options;
  Fill(InputRoot::kLyapunov, &options);
  return options;
}

}  // namespace gearrattle::cli
