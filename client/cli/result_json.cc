#include "result_json.h"

#include "gearrattle/v1/options.pb.h"
#include "input_schema.h"

namespace gearrattle::cli {
namespace gp = google::protobuf;
namespace {

using FieldType = gp::FieldDescriptor::CppType;

// A message as the list of its fields' values (an element of a repeated message).
Json Tuple(const gp::Message& m) {
  Json tuple = Json::array();
  const gp::Descriptor* type = m.GetDescriptor();
  for (int i = 0; i < type->field_count(); ++i) tuple.push_back(ScalarJson(m, type->field(i), -1));
  return tuple;
}

void AddFields(const gp::Message* message, const gp::Descriptor* type, const std::string& prefix,
               Json* out);

void AddField(const gp::Message* m, const gp::FieldDescriptor* f, const std::string& prefix,
              Json* out) {
  const std::string key = prefix + f->name();
  if (f->options().GetExtension(gearrattle::v1::output).omit()) return;
  if (f->is_repeated()) {
    Json list = Json::array();
    const int size = m != nullptr ? m->GetReflection()->FieldSize(*m, f) : 0;
    for (int i = 0; i < size; ++i) {
      list.push_back(f->cpp_type() == FieldType::CPPTYPE_MESSAGE
                         ? Tuple(m->GetReflection()->GetRepeatedMessage(*m, f, i))
                         : ScalarJson(*m, f, i));
    }
    (*out)[key] = std::move(list);
    return;
  }
  if (f->cpp_type() != FieldType::CPPTYPE_MESSAGE) {
    (*out)[key] = m != nullptr ? ScalarJson(*m, f, -1) : Json(nullptr);
    return;
  }
  const gp::Message* child = m != nullptr && m->GetReflection()->HasField(*m, f)
                                 ? &m->GetReflection()->GetMessage(*m, f)
                                 : nullptr;
  const gearrattle::v1::OutputOptions& output = f->options().GetExtension(gearrattle::v1::output);
  if (output.nest()) {
    if (child == nullptr) {
      (*out)[key] = nullptr;
    } else {
      Json nested = Json::object();
      AddFields(child, f->message_type(), "", &nested);
      (*out)[key] = std::move(nested);
    }
    return;
  }
  AddFields(child, f->message_type(), output.flatten() ? prefix : key + "_", out);
}

// `message` null: the keys of `type`, all null.
void AddFields(const gp::Message* message, const gp::Descriptor* type, const std::string& prefix,
               Json* out) {
  for (int i = 0; i < type->field_count(); ++i) AddField(message, type->field(i), prefix, out);
}

}  // namespace

Json ScalarJson(const gp::Message& m, const gp::FieldDescriptor* f, int index) {
  const gp::Reflection* r = m.GetReflection();
  const bool repeated = index >= 0;
  switch (f->cpp_type()) {
    case FieldType::CPPTYPE_DOUBLE:
      return repeated ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f);
    case FieldType::CPPTYPE_FLOAT:
      return repeated ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f);
    case FieldType::CPPTYPE_INT32:
      return repeated ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f);
    case FieldType::CPPTYPE_INT64:
      return repeated ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f);
    case FieldType::CPPTYPE_UINT32:
      return repeated ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f);
    case FieldType::CPPTYPE_UINT64:
      return repeated ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f);
    case FieldType::CPPTYPE_BOOL:
      return repeated ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f);
    case FieldType::CPPTYPE_STRING:
      return repeated ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
    case FieldType::CPPTYPE_ENUM:
      return EnumValueName(repeated ? r->GetRepeatedEnum(m, f, index) : r->GetEnum(m, f));
    case FieldType::CPPTYPE_MESSAGE: break;
  }
  return nullptr;
}

std::string EnumValueName(const gp::EnumValueDescriptor* value) { return ChoiceName(value); }

void AddFlatFields(const gp::Message& message, Json* out) {
  AddFields(&message, message.GetDescriptor(), "", out);
}

Json FlatJson(const gp::Message& message) {
  Json json = Json::object();
  AddFlatFields(message, &json);
  return json;
}

}  // namespace gearrattle::cli
