#include "reference_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../errors.h"

namespace gearrattle::cli {
namespace {

// The expected values of a case: given ("expected", or "result" as in the reference
// data), or every result key of a printed object. A printed line of a kind with rows is
// the first row of its result.
Json ExpectedOf(const Json& object, const ResultKind& kind) {
  if (object.contains("expected")) return object["expected"];
  if (object.contains("result")) return object["result"];
  Json expected = ExpectedFromOutput(kind, object);
  if (!kind.has_rows()) return expected;
  Json rows = Json::array();
  if (!expected.empty()) rows.push_back(std::move(expected));
  return rows;
}

void CheckExpected(const ReferenceCase& reference, bool requests_allowed) {
  const Json& expected = reference.expected;
  const bool empty = expected.is_null() || expected.empty();
  if (empty && requests_allowed) return;
  const std::string where = "case '" + reference.name + "'";
  if (empty) throw UsageError(where + ": nothing to compare (no expected values)");
  if (!reference.kind->has_rows() && !expected.is_object()) {
    throw UsageError(where + ": \"expected\" must be an object of fields");
  }
  if (reference.kind->has_rows()) {
    if (!expected.is_array()) {
      throw UsageError(where + ": \"expected\" of a " + reference.kind->name +
                       " result must be a list of " + reference.kind->row_noun + "s");
    }
    for (const Json& row : expected) {
      if (!row.is_object()) {
        throw UsageError(where + ": each " + std::string(reference.kind->row_noun) +
                         " must be an object of fields");
      }
    }
  }
}

// The case's "name", or `fallback` (its place in the file).
std::string NameOr(const Json& object, const std::string& fallback) {
  const auto name = object.find("name");
  return name != object.end() && name->is_string() ? name->get<std::string>() : fallback;
}

ReferenceCase CaseFromObject(const Json& object, const ResultKind& kind, const std::string& name,
                             const Json& file_tolerances, bool requests_allowed) {
  ReferenceCase reference;
  reference.name = name;
  const std::string where = "case '" + reference.name + "'";
  reference.kind = &kind;
  if (!object.contains("params")) {
    throw UsageError(where + ": no \"params\" object (the request to re-run; `gearrattle pin` "
                             "writes it, docs/cli.md)");
  }
  reference.params = object["params"];
  reference.expected = ExpectedOf(object, *reference.kind);
  CheckExpected(reference, requests_allowed);
  reference.tolerances = file_tolerances.is_object() ? file_tolerances : Json::object();
  reference.own_tolerances = Json::object();
  if (object.contains("tolerances")) {
    if (!object["tolerances"].is_object()) {
      throw UsageError(where + ": \"tolerances\" must be an object");
    }
    reference.own_tolerances = object["tolerances"];
    for (const auto& [field, tolerance] : object["tolerances"].items()) {
      reference.tolerances[field] = tolerance;
    }
  }
  return reference;
}

// Whether `output` belongs to the result of `group`, a case of a kind with rows whose
// last printed line was `last`.
bool Continues(const ReferenceCase& group, const Json& last, const ResultKind& kind,
               const Json& output) {
  if (group.kind != &kind) return false;
  if (kind.continues != nullptr) return kind.continues(last, output);
  return group.params == output.value("params", Json());
}

// Printed objects in order, with the name each gets as a case of its own. Consecutive
// lines of a kind with rows that belong together (ResultKind::continues) join one case,
// named `stem`, then stem#2, ...
std::vector<ReferenceCase> CasesFromOutputs(const std::vector<Json>& outputs,
                                            const std::vector<std::string>& names,
                                            const std::string& stem, bool requests_allowed) {
  std::vector<ReferenceCase> cases;
  std::vector<Json> lines;  // the printed lines of the last case, when it has rows
  int groups = 0;
  const auto close_group = [&] {
    const ResultKind& kind = *cases.back().kind;
    if (kind.params_of_lines != nullptr) cases.back().params = kind.params_of_lines(lines);
    lines.clear();
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Json& output = outputs[i];
    if (!output.is_object()) throw UsageError(names[i] + ": expected a JSON object");
    const ResultKind& kind = KindOf(output, names[i]);
    if (!lines.empty() && Continues(cases.back(), lines.back(), kind, output)) {
      cases.back().expected.push_back(ExpectedFromOutput(kind, output));
      lines.push_back(output);
      continue;
    }
    if (!lines.empty()) close_group();
    // A case written by hand may carry its name; a gearbox line's "name" is its gear's.
    std::string name = NameOr(output, names[i]);
    if (kind.has_rows()) {
      name = stem;
      if (++groups > 1) name += '#' + std::to_string(groups);
      lines.push_back(output);
    }
    cases.push_back(CaseFromObject(output, kind, name, Json::object(), requests_allowed));
  }
  if (!lines.empty()) close_group();
  return cases;
}

// The kind of a case of the project's format: its "kind", a steady state by default.
const ResultKind& CaseKind(const Json& object, const std::string& where) {
  if (!object.is_object()) throw UsageError(where + ": expected a JSON object");
  return object.contains("kind") ? KindOf(object, where) : KindNamed("steady", where);
}

ReferenceFile FileFromDocument(const Json& document, const std::string& stem,
                               bool requests_allowed) {
  ReferenceFile file;
  file.tolerances = Json::object();
  if (document.is_object() && document.contains("cases")) {
    const Json& list = document["cases"];
    if (!list.is_array()) throw UsageError("\"cases\" must be an array");
    file.tolerances = document.value("tolerances", Json::object());
    file.pinned = document.value("pinned", Json());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string place = stem + "[" + std::to_string(i) + "]";
      const ResultKind& kind = CaseKind(list[i], place);
      file.cases.push_back(
          CaseFromObject(list[i], kind, NameOr(list[i], place), file.tolerances, requests_allowed));
    }
  } else if (document.is_object()) {
    file.cases = CasesFromOutputs({document}, {stem}, stem, requests_allowed);
  } else if (document.is_array()) {
    std::vector<Json> outputs(document.begin(), document.end());
    std::vector<std::string> names;
    for (std::size_t i = 0; i < outputs.size(); ++i)
      names.push_back(stem + "[" + std::to_string(i) + "]");
    file.cases = CasesFromOutputs(outputs, names, stem, requests_allowed);
  } else {
    throw UsageError("expected a JSON object or array at the top level");
  }
  return file;
}

// JSON Lines: one printed object per line, named after its index (or its line).
ReferenceFile FileFromJsonLines(const std::string& text, const std::string& stem,
                                bool requests_allowed) {
  std::vector<Json> outputs;
  std::vector<std::string> names;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    outputs.push_back(Json::parse(line));  // throws parse_error, reported by the caller
    const Json& object = outputs.back();
    names.push_back(stem + "[" +
                    (object.is_object() && object.contains("index") ? object["index"].dump()
                                                                    : std::to_string(number)) +
                    "]");
  }
  ReferenceFile file;
  file.tolerances = Json::object();
  file.cases = CasesFromOutputs(outputs, names, stem, requests_allowed);
  return file;
}

}  // namespace

ReferenceFile LoadReferenceFile(const std::string& path, bool requests_allowed) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw UsageError("--reference: cannot read '" + path + "'");
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  const std::string text = buffer.str();
  const std::string stem = std::filesystem::path(path).stem().string();

  ReferenceFile file;
  try {
    try {
      file = FileFromDocument(Json::parse(text), stem, requests_allowed);
    } catch (const Json::parse_error& whole_file_error) {
      try {
        file = FileFromJsonLines(text, stem, requests_allowed);
      } catch (const Json::parse_error&) {
        throw UsageError("is neither JSON nor JSON Lines: " + std::string(whole_file_error.what()));
      }
    }
  } catch (const UsageError& error) {
    throw UsageError("--reference '" + path + "': " + error.what());
  }
  if (file.cases.empty()) throw UsageError("--reference '" + path + "' holds no case");
  return file;
}

}  // namespace gearrattle::cli
