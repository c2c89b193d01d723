#include "params_json.h"

#include <optional>

#include "errors.h"
#include "message_json.h"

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

// The model and options fields of a request message (either may be missing).
struct RequestParts {
  const gp::FieldDescriptor* model = nullptr;
  const gp::FieldDescriptor* options = nullptr;
  InputRoot options_root = InputRoot::kModel;  // kModel: no options message
};

RequestParts PartsOf(const gp::Descriptor* request) {
  RequestParts parts;
  for (int i = 0; i < request->field_count(); ++i) {
    const gp::FieldDescriptor* f = request->field(i);
    if (f->message_type() == nullptr) continue;
    if (f->message_type() == v1::ModelSpec::descriptor()) {
      parts.model = f;
    } else if (const std::optional<InputRoot> root = OptionsRootOf(f->message_type())) {
      parts.options = f;
      parts.options_root = *root;
    }
  }
  return parts;
}

// Whether the request's model field holds its inputs: not when the request is of a
// coupled system (the other member of the model's oneof).
bool HoldsModel(const RequestParts& parts, const gp::Message& request) {
  if (parts.model == nullptr) return false;
  const gp::OneofDescriptor* oneof = parts.model->containing_oneof();
  const gp::Reflection* r = request.GetReflection();
  return oneof == nullptr || !r->HasOneof(request, oneof) || r->HasField(request, parts.model);
}

bool IsOwnArgument(const RequestParts& parts, const gp::FieldDescriptor* f) {
  return f != nullptr && f != parts.model && f != parts.options;
}

std::string KnownKeys(InputRoot options_root, const gp::Descriptor* request) {
  std::string keys;
  for (const InputField& field : InputSchema::Get().fields()) {
    if (field.root == InputRoot::kModel || field.root == options_root) keys += " " + field.key;
  }
  if (request == nullptr) return keys;
  const RequestParts parts = PartsOf(request);
  for (int i = 0; i < request->field_count(); ++i) {
    if (IsOwnArgument(parts, request->field(i))) keys += " " + request->field(i)->name();
  }
  return keys;
}

// The inputs of `params` (those of the model and of `options_root`), with the request's
// own arguments set in `request` when there is one.
ModelInputs ReadInputs(const Json& params, InputRoot options_root, gp::Message* request,
                       const std::string& context) {
  if (!params.is_object()) {
    throw UsageError(context + " must be a JSON object, got " + params.dump());
  }
  const RequestParts parts =
      request != nullptr ? PartsOf(request->GetDescriptor()) : RequestParts();
  ModelInputs inputs;
  for (const auto& [key, value] : params.items()) {
    const std::string where = context + "." + key;
    if (value.is_null()) continue;  // null reads as "unset": the server's default
    if (request != nullptr) {
      const gp::FieldDescriptor* own = request->GetDescriptor()->FindFieldByName(key);
      if (IsOwnArgument(parts, own)) {
        SetFieldFromJson(value, own, request, where);
        continue;
      }
    }
    bool micrometres = false;
    const InputField* field = InputSchema::Get().Find(key, options_root, &micrometres);
    if (field == nullptr) {
      throw UsageError(
          where + ": unknown parameter; known:" +
          KnownKeys(options_root, request != nullptr ? request->GetDescriptor() : nullptr));
    }
    inputs.SetFromJson(*field, value, micrometres, where);
  }
  return inputs;
}

void AddInputs(InputRoot root, const gp::Message& message, Json* params) {
  for (const InputField& field : InputSchema::Get().fields()) {
    if (field.root != root) continue;
    Json value = ValueOf(field, message);
    if (!value.is_null()) (*params)[field.key] = std::move(value);
  }
}

}  // namespace

ModelInputs ModelInputsFromJson(const Json& params, const std::string& context) {
  ModelInputs inputs = ReadInputs(params, InputRoot::kSteady, nullptr, context);
  try {
    static_cast<void>(inputs.ToModelSpec());
  } catch (const UsageError& error) {
    throw UsageError(context + ": " + error.what());
  }
  return inputs;
}

Json ParamsJsonFromSpec(const v1::ModelSpec& spec, const v1::SteadyOptions& options) {
  Json params = Json::object();
  AddInputs(InputRoot::kModel, spec, &params);
  AddInputs(InputRoot::kSteady, options, &params);
  return params;
}

Json RequestParamsJson(const gp::Message& request) {
  const RequestParts parts = PartsOf(request.GetDescriptor());
  const gp::Reflection* r = request.GetReflection();
  Json params = Json::object();
  if (HoldsModel(parts, request))
    AddInputs(InputRoot::kModel, r->GetMessage(request, parts.model), &params);
  if (parts.options != nullptr) {
    AddInputs(parts.options_root, r->GetMessage(request, parts.options), &params);
  }
  const gp::Descriptor* type = request.GetDescriptor();
  for (int i = 0; i < type->field_count(); ++i) {
    const gp::FieldDescriptor* f = type->field(i);
    if (!IsOwnArgument(parts, f)) continue;
    const bool set = f->is_repeated() ? r->FieldSize(request, f) > 0 : r->HasField(request, f);
    if (set) params[f->name()] = FieldToJson(request, f);
  }
  return params;
}

void RequestFromParamsJson(const Json& params, gp::Message* request, const std::string& context) {
  const RequestParts parts = PartsOf(request->GetDescriptor());
  const ModelInputs inputs = ReadInputs(params, parts.options_root, request, context);
  const gp::Reflection* r = request->GetReflection();
  try {
    // A params object with a "system" (read above) is a system's: no model to fill.
    if (HoldsModel(parts, *request))
      r->MutableMessage(request, parts.model)->CopyFrom(inputs.ToModelSpec());
    if (parts.options != nullptr) {
      inputs.FillOptions(parts.options_root, r->MutableMessage(request, parts.options));
    }
  } catch (const UsageError& error) {
    throw UsageError(context + ": " + error.what());
  }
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
