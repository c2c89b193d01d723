// Result messages as the flat JSON objects the CLI prints (and the Python client's dicts
// repeat), by rules read off the proto rather than a list of keys, so that a new result
// field needs no client change:
//   - a scalar field becomes "<prefix><name>": its value;
//   - an enum becomes its value's name without the type's prefix, lower case
//     (IMPACT_STATUS_DOUBLE_SIDED -> "double_sided");
//   - a repeated scalar becomes a list; a repeated message a list of lists of its
//     fields' values in field order (the Floquet multipliers as [re, im] pairs);
//   - a nested message with (output).flatten joins with the same prefix; one with
//     (output).nest becomes an object of its own; any other adds its fields with the
//     prefix "<name>_" (StrobePoint strobe -> strobe_x_m, strobe_v_m_s). An unset
//     nested message gives its keys as null;
//   - a field with (output).omit (a coupled system's part of a shared message) is left
//     out: the system commands print their answers by their own keys (system_json.h).
#pragma once

#include <google/protobuf/message.h>

#include <string>

#include "cli_json.h"

namespace gearrattle::cli {

// Adds the fields of `message` to `out` (an object) by the rules above.
void AddFlatFields(const google::protobuf::Message& message, Json* out);

// `message` as one object by the same rules.
Json FlatJson(const google::protobuf::Message& message);

// One value of a scalar field (`index` >= 0: an element of a repeated field), an enum by
// its printed name; null for a message field.
Json ScalarJson(const google::protobuf::Message& message,
                const google::protobuf::FieldDescriptor* field, int index);

// An enum value's printed name: IMPACT_STATUS_DOUBLE_SIDED -> "double_sided".
std::string EnumValueName(const google::protobuf::EnumValueDescriptor* value);

}  // namespace gearrattle::cli
