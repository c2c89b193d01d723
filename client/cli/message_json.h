// The parts of a request that are not inputs of the schema (input_schema.h) but the
// command's own arguments (ContinuationOptions, a SweepAxis, a DiagramDirection), as
// plain JSON read off the proto, so that a saved output can pin them without a list of
// their fields here:
//   - a field is written when it is set (a repeated one when it is not empty), under its
//     proto name;
//   - an enum by its printed name (ChoiceName: SWEEP_PARAMETER_FREQUENCY_HZ is
//     "frequency_hz"), a nested message as an object, a repeated field as a list.
// Reading accepts exactly what writing produces (and whole numbers written as 3.0).
#pragma once

#include <google/protobuf/message.h>

#include <string>

#include "cli_json.h"

namespace gearrattle::cli {

// The value of one set field of `message`, by the rules above.
Json FieldToJson(const google::protobuf::Message& message,
                 const google::protobuf::FieldDescriptor* field);

// Every set field of `message` as an object.
Json MessageToJson(const google::protobuf::Message& message);

// Sets `field` of `message` from `value`; throws UsageError naming `where` for a value of
// the wrong type, an unknown enum name or an unknown key of a nested object.
void SetFieldFromJson(const Json& value, const google::protobuf::FieldDescriptor* field,
                      google::protobuf::Message* message, const std::string& where);

// Sets every field of `message` that `object` holds (a file's whole message).
void MessageFromJson(const Json& object, google::protobuf::Message* message,
                     const std::string& where);

}  // namespace gearrattle::cli
