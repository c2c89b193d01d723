"""Result messages as the flat dicts that `gearrattle ... --json` prints, by the rules the
CLI applies (client/cli/result_json.h), read off the proto rather than a list of keys:

- a scalar field becomes "<prefix><name>": its value;
- an enum becomes its value's name without the type's prefix, lower case;
- a repeated scalar becomes a list; a repeated message a list of lists of its fields'
  values in field order;
- a nested message with (output).flatten joins with the same prefix; one with
  (output).nest becomes a dict of its own; any other adds its fields with the prefix
  "<name>_". An unset nested message gives its keys as None;
- a field with (output).omit (a coupled system's part of a shared message) is left out.
"""

from google.protobuf.descriptor import FieldDescriptor

from gearrattle._stubs import options_pb2
from gearrattle.schema import choice_name


def _scalar(field, value):
    if field.type == FieldDescriptor.TYPE_ENUM:
        return choice_name(field.enum_type.values_by_number[value])
    return value


def _tuple(message):
    return [_scalar(f, getattr(message, f.name)) for f in message.DESCRIPTOR.fields]


def _add_fields(message, descriptor, prefix, out):
    for field in descriptor.fields:
        key = prefix + field.name
        if field.GetOptions().Extensions[options_pb2.output].omit:
            continue  # a system's part of a shared message
        if field.label == FieldDescriptor.LABEL_REPEATED:
            values = getattr(message, field.name) if message is not None else []
            if field.type == FieldDescriptor.TYPE_MESSAGE:
                out[key] = [_tuple(item) for item in values]
            else:
                out[key] = [_scalar(field, item) for item in values]
            continue
        if field.type != FieldDescriptor.TYPE_MESSAGE:
            out[key] = _scalar(field, getattr(message, field.name)) if message is not None else None
            continue
        child = getattr(message, field.name) if (
            message is not None and message.HasField(field.name)) else None
        output = field.GetOptions().Extensions[options_pb2.output]
        if output.nest:
            out[key] = None if child is None else flat_fields(child)
        else:
            _add_fields(child, field.message_type, prefix if output.flatten else key + "_", out)


def add_flat_fields(message, out):
    _add_fields(message, message.DESCRIPTOR, "", out)
    return out


def flat_fields(message):
    """The message as one flat dict by the rules above."""
    return add_flat_fields(message, {})
