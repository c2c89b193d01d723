#include "junit_report.h"

#include <ctime>
#include <fstream>
#include <sstream>

#include "../errors.h"
#include "../number_parsing.h"
#include "../text_table.h"
#include "../output_stream.h"
#include "xml_text.h"

namespace gearrattle::cli {
namespace {

struct Counts {
  int failures = 0;
  int errors = 0;
  double seconds = 0.0;
};

Counts CountsOf(const std::vector<CaseResult>& cases) {
  Counts counts;
  for (const CaseResult& result : cases) {
    if (result.outcome() == CaseResult::Outcome::kFailed) ++counts.failures;
    if (result.outcome() == CaseResult::Outcome::kError) ++counts.errors;
    counts.seconds += result.seconds;
  }
  return counts;
}

std::string Seconds(double seconds) { return FormatForReading(seconds, 6); }

// Now in UTC, as the JUnit schema's timestamp (ISO 8601 without a zone).
std::string Timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}

// The failing fields, one per line, with what was expected, what came and the bound.
std::string FailureText(const CaseResult& result) {
  std::string text;
  for (const FieldComparison& row : result.fields) {
    if (row.verdict != FieldComparison::Verdict::kMismatch) continue;
    text += row.field + ": expected " + row.expected + ", got " + row.got;
    if (!row.difference.empty()) text += ", |diff| " + row.difference;
    text += ", tolerance " + row.tolerance + "\n";
  }
  return text.empty() ? result.Summary() + "\n" : text;
}

void WriteCase(const CaseResult& result, std::ostream& out) {
  out << "    <testcase name=\"" << XmlAttribute(result.name) << "\" classname=\"gearrattle.check."
      << XmlAttribute(result.kind) << "\" time=\"" << Seconds(result.seconds) << "\"";
  switch (result.outcome()) {
    case CaseResult::Outcome::kPassed: out << "/>\n"; return;
    case CaseResult::Outcome::kFailed:
      out << ">\n      <failure message=\"" << XmlAttribute(result.Summary()) << "\" type=\""
          << (result.compared == 0 ? "nothing_compared" : "mismatch") << "\">"
          << XmlText(FailureText(result)) << "</failure>\n";
      break;
    case CaseResult::Outcome::kError:
      out << ">\n      <error message=\"" << XmlAttribute(result.Summary()) << "\" type=\"rpc\">"
          << XmlText(result.error) << "</error>\n";
      break;
  }
  out << "    </testcase>\n";
}

}  // namespace

std::string JUnitXml(const JUnitReport& report) {
  const Counts counts = CountsOf(report.cases);
  std::ostringstream out;
  const std::string totals = "tests=\"" + std::to_string(report.cases.size()) + "\" failures=\"" +
                             std::to_string(counts.failures) + "\" errors=\"" +
                             std::to_string(counts.errors) + "\" skipped=\"0\" time=\"" +
                             Seconds(counts.seconds) + "\"";
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<testsuites name=\"gearrattle check\" " << totals << ">\n"
      << "  <testsuite name=\"" << XmlAttribute(report.suite) << "\" " << totals
      << " timestamp=\"" << Timestamp() << "\">\n";
  if (!report.properties.empty()) {
    out << "    <properties>\n";
    for (const auto& [name, value] : report.properties) {
      out << "      <property name=\"" << XmlAttribute(name) << "\" value=\"" << XmlAttribute(value)
          << "\"/>\n";
    }
    out << "    </properties>\n";
  }
  for (const CaseResult& result : report.cases) WriteCase(result, out);
  if (!report.warnings.empty()) {
    std::string warnings;
    for (const std::string& warning : report.warnings) warnings += warning + "\n";
    out << "    <system-err>" << XmlText(warnings) << "</system-err>\n";
  }
  out << "  </testsuite>\n</testsuites>\n";
  return out.str();
}

std::ofstream OpenJUnit(const std::string& path) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw UsageError("--junit: cannot write '" + path + "'");
  return file;
}

void WriteJUnit(std::ofstream& file, const std::string& path, const JUnitReport& report) {
  file << JUnitXml(report);
  CloseWritten(file, "--junit '" + path + "'");
}

}  // namespace gearrattle::cli
