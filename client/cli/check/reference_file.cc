#include "reference_file.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "../errors.h"

namespace gearrattle::cli {
namespace {

// Keys of CLI output that describe the run rather than its result: never compared.
const std::set<std::string>& NotResultKeys() {
  static const std::set<std::string> keys = {
      "params",      "name",     "cache_key",    "cache_hit",  "wall_time_s",
      "message",     "resolved", "statistics",   "index",      "inner_index",
      "outer_index", "value",    "outer_value",  "parameter",  "outer_parameter",
      "valid",       "error",    "continuation", "tolerances",
  };
  return keys;
}

// A steady --json object or a sweep --json line: everything but the run's description.
Json ExpectedFromOutput(const Json& output) {
  std::set<std::string> skipped = NotResultKeys();
  // A sweep line repeats its swept value under the parameter's own name.
  for (const char* key : {"parameter", "outer_parameter"}) {
    if (output.contains(key) && output[key].is_string())
      skipped.insert(output[key].get<std::string>());
  }
  Json expected = Json::object();
  for (const auto& [key, value] : output.items()) {
    if (!skipped.count(key)) expected[key] = value;
  }
  return expected;
}

ReferenceCase CaseFromObject(const Json& object, const std::string& default_name,
                             const Json& file_tolerances) {
  if (!object.is_object()) throw UsageError(default_name + ": expected a JSON object");
  ReferenceCase reference;
  reference.name = object.contains("name") && object["name"].is_string()
                       ? object["name"].get<std::string>()
                       : default_name;
  if (!object.contains("params")) {
    throw UsageError("case '" + reference.name + "': no \"params\" object");
  }
  reference.params = object["params"];
  if (object.contains("expected")) {
    reference.expected = object["expected"];
  } else if (object.contains("result")) {
    reference.expected = object["result"];  // the shape of shared/reference/public.json
  } else {
    reference.expected = ExpectedFromOutput(object);
  }
  if (!reference.expected.is_object() || reference.expected.empty()) {
    throw UsageError("case '" + reference.name + "': nothing to compare (no expected values)");
  }
  reference.tolerances = file_tolerances.is_object() ? file_tolerances : Json::object();
  if (object.contains("tolerances")) {
    if (!object["tolerances"].is_object()) {
      throw UsageError("case '" + reference.name + "': \"tolerances\" must be an object");
    }
    for (const auto& [field, tolerance] : object["tolerances"].items()) {
      reference.tolerances[field] = tolerance;
    }
  }
  return reference;
}

std::vector<ReferenceCase> CasesFromDocument(const Json& document, const std::string& stem) {
  std::vector<ReferenceCase> cases;
  if (document.is_object() && document.contains("cases")) {
    const Json& list = document["cases"];
    if (!list.is_array()) throw UsageError("\"cases\" must be an array");
    const Json tolerances = document.value("tolerances", Json::object());
    for (std::size_t i = 0; i < list.size(); ++i) {
      cases.push_back(CaseFromObject(list[i], stem + "[" + std::to_string(i) + "]", tolerances));
    }
  } else if (document.is_object()) {
    cases.push_back(CaseFromObject(document, stem, Json::object()));
  } else if (document.is_array()) {
    for (std::size_t i = 0; i < document.size(); ++i) {
      cases.push_back(
          CaseFromObject(document[i], stem + "[" + std::to_string(i) + "]", Json::object()));
    }
  } else {
    throw UsageError("expected a JSON object or array at the top level");
  }
  return cases;
}

// `sweep --json` output: one object per line, each a case named after its index.
std::vector<ReferenceCase> CasesFromJsonLines(const std::string& text, const std::string& stem) {
  std::vector<ReferenceCase> cases;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const Json object = Json::parse(line);  // throws parse_error, reported by the caller
    const std::string name =
        stem + "[" + (object.contains("index") ? object["index"].dump() : std::to_string(number)) +
        "]";
    cases.push_back(CaseFromObject(object, name, Json::object()));
  }
  return cases;
}

}  // namespace

std::vector<ReferenceCase> LoadReferenceFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw UsageError("--reference: cannot read '" + path + "'");
  std::ostringstream buffer;
  buffer << file.rdbuf();
  const std::string text = buffer.str();
  const std::string stem = std::filesystem::path(path).stem().string();

  std::vector<ReferenceCase> cases;
  try {
    cases = CasesFromDocument(Json::parse(text), stem);
  } catch (const Json::parse_error& whole_file_error) {
    try {
      cases = CasesFromJsonLines(text, stem);
    } catch (const Json::parse_error&) {
      throw UsageError("--reference '" + path +
                       "' is neither JSON nor JSON Lines: " + whole_file_error.what());
    }
  } catch (const UsageError& error) {
    throw UsageError("--reference '" + path + "': " + error.what());
  }
  if (cases.empty()) throw UsageError("--reference '" + path + "' holds no case");
  return cases;
}

}  // namespace gearrattle::cli
