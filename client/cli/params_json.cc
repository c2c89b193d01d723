#include "params_json.h"

#include "errors.h"

namespace gearrattle::cli {
namespace gp = google::protobuf;
namespace v1 = gearrattle::v1;
namespace {

using FieldType = gp::FieldDescriptor::CppType;

// The message that holds `field` inside `root`, or nullptr when a message on the way is
// not set (then neither is the field).
const gp::Message* HolderOf(const InputField& field, const gp::Message& root) {
  const gp::Message* message = &root;
  for (std::size_t i = 0; i + 1 < field.path.size(); ++i) {
    if (!message->GetReflection()->HasField(*message, field.path[i])) return nullptr;
    message = &message->GetReflection()->GetMessage(*message, field.path[i]);
  }
  return message;
}

Json ElementJson(const gp::Message& element) {
  Json object = Json::object();
  const gp::Descriptor* type = element.GetDescriptor();
  for (int i = 0; i < type->field_count(); ++i) {
    const gp::FieldDescriptor* f = type->field(i);
    if (f->cpp_type() == FieldType::CPPTYPE_DOUBLE) {
      object[f->name()] = element.GetReflection()->GetDouble(element, f);
    } else {
      object[f->name()] = element.GetReflection()->GetInt32(element, f);
    }
  }
  return object;
}

// The field's value as JSON, or null when it is not set.
Json ValueOf(const InputField& field, const gp::Message& root) {
  const gp::Message* holder = HolderOf(field, root);
  if (holder == nullptr) return nullptr;
  const gp::Reflection* r = holder->GetReflection();
  const gp::FieldDescriptor* f = field.field();
  if (f->is_repeated()) {
    if (r->FieldSize(*holder, f) == 0) return nullptr;
    Json list = Json::array();
    for (int i = 0; i < r->FieldSize(*holder, f); ++i) {
      list.push_back(ElementJson(r->GetRepeatedMessage(*holder, f, i)));
    }
    return list;
  }
  if (f->has_presence() && !r->HasField(*holder, f)) return nullptr;
  switch (f->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE: return r->GetDouble(*holder, f);
    case FieldType::CPPTYPE_INT32: return r->GetInt32(*holder, f);
    case FieldType::CPPTYPE_ENUM: {
      const gp::EnumValueDescriptor* value = r->GetEnum(*holder, f);
      // UNSPECIFIED is "unset": the server's default applies.
      return value->number() == 0 ? Json(nullptr) : Json(ChoiceName(value));
    }
    default: return nullptr;
  }
}

std::string KnownKeys() {
  std::string keys;
  for (const InputField& field : InputSchema::Get().fields()) {
    if (field.root == InputRoot::kModel || field.root == InputRoot::kSteady) keys += " " + field.key;
  }
  return keys;
}

}  // namespace

ModelInputs ModelInputsFromJson(const Json& params, const std::string& context) {
  if (!params.is_object()) {
    throw UsageError(context + " must be a JSON object, got " + params.dump());
  }
  ModelInputs inputs;
  for (const auto& [key, value] : params.items()) {
    const std::string where = context + "." + key;
    if (value.is_null()) continue;  // null reads as "unset": the server's default
    bool micrometres = false;
    const InputField* field = InputSchema::Get().Find(key, &micrometres);
    if (field == nullptr) throw UsageError(where + ": unknown parameter; known:" + KnownKeys());
    inputs.SetFromJson(*field, value, micrometres, where);
  }
  try {
    static_cast<void>(inputs.ToModelSpec());
  } catch (const UsageError& error) {
    throw UsageError(context + ": " + error.what());
  }
  return inputs;
}

Json ParamsJsonFromSpec(const v1::ModelSpec& spec, const v1::SteadyOptions& options) {
  Json params = Json::object();
  for (const InputField& field : InputSchema::Get().fields()) {
    if (field.root != InputRoot::kModel && field.root != InputRoot::kSteady) continue;
    const gp::Message& root = field.root == InputRoot::kModel
                                  ? static_cast<const gp::Message&>(spec)
                                  : static_cast<const gp::Message&>(options);
    Json value = ValueOf(field, root);
    if (!value.is_null()) params[field.key] = std::move(value);
  }
  return params;
}

v1::ModelSpec MergeOverDefaults(const v1::ModelSpec& defaults, const v1::ModelSpec& request) {
  v1::ModelSpec merged = defaults;
  merged.MergeFrom(request);
  return merged;
}

v1::ModelSpec MergeOverDefaults(const v1::DescribeResponse& server, const v1::ModelSpec& request) {
  v1::ModelSpec merged = MergeOverDefaults(server.defaults(), request);
  if (request.loading().has_loose_gear()) {
    v1::LooseGear loose = server.loose_gear_defaults();
    loose.MergeFrom(request.loading().loose_gear());  // repeated fields append: none default
    *merged.mutable_loading()->mutable_loose_gear() = std::move(loose);
  }
  return merged;
}

}  // namespace gearrattle::cli
