// The JUnit XML report of a check (`check --junit FILE`), as CI systems read it
// (GitLab's artifacts:reports:junit, Jenkins, GitHub actions that publish test
// results): one <testsuite> named after the reference file, one <testcase> per
// reference case (classname gearrattle.check.<kind>), a <failure> naming the fields
// that differ, with each one's expected and got values and tolerance in its text, or an
// <error> for a case that could not be run. Server and pinned versions are properties,
// warnings (a version that differs) the suite's <system-err>.
#pragma once

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "case_check.h"

namespace gearrattle::cli {

struct JUnitReport {
  std::string suite;  // the reference file's stem
  std::vector<CaseResult> cases;
  std::vector<std::pair<std::string, std::string>> properties;
  std::vector<std::string> warnings;
};

std::string JUnitXml(const JUnitReport& report);

// Opens (truncates) the report's file before anything runs; throws UsageError.
std::ofstream OpenJUnit(const std::string& path);

// Writes the report and closes the file; throws OutputError naming --junit and the
// system's reason.
void WriteJUnit(std::ofstream& file, const std::string& path, const JUnitReport& report);

}  // namespace gearrattle::cli
