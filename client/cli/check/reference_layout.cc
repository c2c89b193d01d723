#include "reference_layout.h"

namespace gearrattle::cli {
namespace {

using ElementLayout = std::string (*)(const Json& element, const std::string& indent);

// The members of `object`, one a line at `indent`, each value compact; the array under
// `list_key` with one element a line, each laid out by `element` one level deeper.
std::string Members(const Json& object, const std::string& indent, const char* list_key,
                    ElementLayout element) {
  std::string text;
  for (const auto& [key, value] : object.items()) {
    if (!text.empty()) text += ",\n";
    text += indent + Json(key).dump() + ": ";
    if (key != list_key || !value.is_array()) {
      text += value.dump();
      continue;
    }
    text += "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      text += (i == 0 ? "\n" : ",\n") + element(value[i], indent + "  ");
    }
    text += "\n" + indent + "]";
  }
  return text;
}

std::string RowLayout(const Json& row, const std::string& indent) { return indent + row.dump(); }

std::string CaseLayout(const Json& reference, const std::string& indent) {
  return indent + "{\n" + Members(reference, indent + "  ", "expected", &RowLayout) + "\n" +
         indent + "}";
}

}  // namespace

std::string ReferenceLayout(const Json& document) {
  return "{\n" + Members(document, "  ", "cases", &CaseLayout) + "\n}\n";
}

}  // namespace gearrattle::cli
