#include "message_json.h"

#include <cmath>
#include <limits>

#include "errors.h"
#include "input_schema.h"
#include "result_json.h"

namespace gearrattle::cli {
namespace gp = google::protobuf;
namespace {

using FieldType = gp::FieldDescriptor::CppType;

Json ValueToJson(const gp::Message& m, const gp::FieldDescriptor* f, int index) {
  if (f->cpp_type() != FieldType::CPPTYPE_MESSAGE) return ScalarJson(m, f, index);
  const gp::Reflection* r = m.GetReflection();
  return MessageToJson(index >= 0 ? r->GetRepeatedMessage(m, f, index) : r->GetMessage(m, f));
}

// A whole number of a JSON value within [low, high], or a UsageError.
double WholeNumber(const Json& value, double low, double high, const std::string& where) {
  if (!value.is_number() || value.get<double>() != std::floor(value.get<double>()) ||
      value.get<double>() < low || value.get<double>() > high) {
    throw UsageError(where + " must be a whole number in [" + Json(low).dump() + ", " +
                     Json(high).dump() + "], got " + value.dump());
  }
  return value.get<double>();
}

template <typename T>
double WholeNumberOf(const Json& value, const std::string& where) {
  return WholeNumber(value, static_cast<double>(std::numeric_limits<T>::lowest()),
                     static_cast<double>(std::numeric_limits<T>::max()), where);
}

void FillMessage(const Json& object, gp::Message* message, const std::string& where);

// Sets (or, for a repeated field, adds) one value.
void SetScalar(const Json& value, const gp::FieldDescriptor* f, gp::Message* m,
               const std::string& where) {
  const gp::Reflection* r = m->GetReflection();
  const bool add = f->is_repeated();
  switch (f->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE:
    case FieldType::CPPTYPE_FLOAT: {
      if (!value.is_number()) throw UsageError(where + " must be a number, got " + value.dump());
      const double number = value.get<double>();
      if (f->cpp_type() == FieldType::CPPTYPE_FLOAT) {
        add ? r->AddFloat(m, f, static_cast<float>(number))
            : r->SetFloat(m, f, static_cast<float>(number));
      } else {
        add ? r->AddDouble(m, f, number) : r->SetDouble(m, f, number);
      }
      return;
    }
    case FieldType::CPPTYPE_INT32: {
      const auto number = static_cast<std::int32_t>(WholeNumberOf<std::int32_t>(value, where));
      add ? r->AddInt32(m, f, number) : r->SetInt32(m, f, number);
      return;
    }
    case FieldType::CPPTYPE_INT64: {
      const auto number = static_cast<std::int64_t>(WholeNumberOf<std::int64_t>(value, where));
      add ? r->AddInt64(m, f, number) : r->SetInt64(m, f, number);
      return;
    }
    case FieldType::CPPTYPE_UINT32: {
      const auto number = static_cast<std::uint32_t>(WholeNumberOf<std::uint32_t>(value, where));
      add ? r->AddUInt32(m, f, number) : r->SetUInt32(m, f, number);
      return;
    }
    case FieldType::CPPTYPE_UINT64: {
      const auto number = static_cast<std::uint64_t>(WholeNumberOf<std::uint64_t>(value, where));
      add ? r->AddUInt64(m, f, number) : r->SetUInt64(m, f, number);
      return;
    }
    case FieldType::CPPTYPE_BOOL:
      if (!value.is_boolean())
        throw UsageError(where + " must be true or false, got " + value.dump());
      add ? r->AddBool(m, f, value.get<bool>()) : r->SetBool(m, f, value.get<bool>());
      return;
    case FieldType::CPPTYPE_STRING:
      if (!value.is_string()) throw UsageError(where + " must be a string, got " + value.dump());
      add ? r->AddString(m, f, value.get<std::string>())
          : r->SetString(m, f, value.get<std::string>());
      return;
    case FieldType::CPPTYPE_ENUM: {
      const gp::EnumValueDescriptor* choice =
          value.is_string() ? FindChoice(f->enum_type(), value.get<std::string>()) : nullptr;
      if (choice == nullptr) {
        throw UsageError(where + " = " + value.dump() + " is not a value of " +
                         f->enum_type()->name());
      }
      add ? r->AddEnum(m, f, choice) : r->SetEnum(m, f, choice);
      return;
    }
    case FieldType::CPPTYPE_MESSAGE:
      FillMessage(value, add ? r->AddMessage(m, f) : r->MutableMessage(m, f), where);
      return;
  }
}

void FillMessage(const Json& object, gp::Message* message, const std::string& where) {
  if (!object.is_object()) throw UsageError(where + " must be an object, got " + object.dump());
  const gp::Descriptor* type = message->GetDescriptor();
  for (const auto& [key, value] : object.items()) {
    const gp::FieldDescriptor* field = type->FindFieldByName(key);
    if (field == nullptr) {
      std::string known;
      for (int i = 0; i < type->field_count(); ++i) known += " " + type->field(i)->name();
      throw UsageError(where + "." + key + ": unknown key; known:" + known);
    }
    SetFieldFromJson(value, field, message, where + "." + key);
  }
}

}  // namespace

Json FieldToJson(const gp::Message& message, const gp::FieldDescriptor* field) {
  if (!field->is_repeated()) return ValueToJson(message, field, -1);
  Json list = Json::array();
  for (int i = 0; i < message.GetReflection()->FieldSize(message, field); ++i) {
    list.push_back(ValueToJson(message, field, i));
  }
  return list;
}

Json MessageToJson(const gp::Message& message) {
  Json object = Json::object();
  const gp::Reflection* r = message.GetReflection();
  const gp::Descriptor* type = message.GetDescriptor();
  for (int i = 0; i < type->field_count(); ++i) {
    const gp::FieldDescriptor* f = type->field(i);
    const bool set = f->is_repeated() ? r->FieldSize(message, f) > 0 : r->HasField(message, f);
    if (set) object[f->name()] = FieldToJson(message, f);
  }
  return object;
}

void SetFieldFromJson(const Json& value, const gp::FieldDescriptor* field, gp::Message* message,
                      const std::string& where) {
  if (value.is_null()) return;  // unset: the server's default
  if (!field->is_repeated()) {
    SetScalar(value, field, message, where);
    return;
  }
  if (!value.is_array()) throw UsageError(where + " must be a list, got " + value.dump());
  message->GetReflection()->ClearField(message, field);
  for (std::size_t i = 0; i < value.size(); ++i) {
    SetScalar(value[i], field, message, where + "[" + std::to_string(i) + "]");
  }
}

void MessageFromJson(const Json& object, gp::Message* message, const std::string& where) {
  FillMessage(object, message, where);
}

}  // namespace gearrattle::cli
