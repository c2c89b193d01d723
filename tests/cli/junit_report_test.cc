// The JUnit report of a check: counts in the suite's attributes, a <failure> naming the
// fields that differ, an <error> for a case that could not run, and text that stays
// well-formed XML whatever the case names and server messages hold.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/check/junit_report.h"
#include "cli/check/xml_text.h"

namespace gearrattle::cli {
namespace {

CaseResult Passed(const std::string& name) {
  CaseResult result{.name = name, .kind = "steady"};
  result.fields.push_back({"x_max_m", "1", "1", "0", "<= 5e-14 (1e-09 b)",
                           FieldComparison::Verdict::kOk});
  result.compared = 1;
  return result;
}

CaseResult Failed(const std::string& name) {
  CaseResult result{.name = name, .kind = "continue"};
  result.fields.push_back({"point[12].x_max_m", "5.78e-05", "5.79e-05", "1e-07",
                           "<= 5e-14 (1e-09 b)", FieldComparison::Verdict::kMismatch});
  result.fields.push_back({"point[12].status", "double_sided", "double_sided", "", "exact",
                           FieldComparison::Verdict::kOk});
  result.compared = 2;
  result.mismatches = 1;
  return result;
}

CaseResult Errored(const std::string& name) {
  CaseResult result{.name = name, .kind = "lyapunov"};
  result.error = "Lyapunov on 127.0.0.1:1 failed: UNAVAILABLE";
  return result;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++count;
  }
  return count;
}

TEST(JUnitReport, CountsEveryCaseAndNamesTheFailingFields) {
  const std::string xml = JUnitXml({"references",
                                    {Passed("a"), Failed("b"), Errored("c"), Passed("d")},
                                    {{"server", "h:1"}},
                                    {}});
  EXPECT_EQ(Count(xml, R"(tests="4" failures="1" errors="1" skipped="0")"), 2u)  // suites, suite
      << xml;
  EXPECT_EQ(Count(xml, "<testcase "), 4u);
  EXPECT_NE(xml.find(R"(<testcase name="b" classname="gearrattle.check.continue")"),
            std::string::npos);
  EXPECT_NE(xml.find(R"(<failure message="1 field(s) differ: point[12].x_max_m" type="mismatch">)"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("point[12].x_max_m: expected 5.78e-05, got 5.79e-05, |diff| 1e-07, "
                     "tolerance &lt;= 5e-14 (1e-09 b)"),
            std::string::npos)
      << xml;
  EXPECT_EQ(xml.find("point[12].status:"), std::string::npos) << "only failing fields";
  EXPECT_NE(xml.find(R"(<error message="not run: Lyapunov on 127.0.0.1:1 failed: UNAVAILABLE")"),
            std::string::npos);
  EXPECT_NE(xml.find(R"(<property name="server" value="h:1"/>)"), std::string::npos);
}

TEST(JUnitReport, ACaseThatComparedNothingFailsAsSuch) {
  CaseResult empty{.name = "e", .kind = "steady"};
  empty.skipped = 2;
  const std::string xml = JUnitXml({"r", {empty}, {}, {}});
  EXPECT_NE(xml.find(R"(failures="1")"), std::string::npos);
  EXPECT_NE(xml.find(R"(type="nothing_compared")"), std::string::npos);
}

TEST(JUnitReport, WarningsGoToTheSuitesSystemErr) {
  const std::string xml = JUnitXml({"r", {Passed("a")}, {}, {"warning: model version differs"}});
  EXPECT_NE(xml.find("<system-err>warning: model version differs\n</system-err>"),
            std::string::npos);
}

TEST(XmlText, EscapesTheSpecialCharactersAndAttributesKeepTheirNewlines) {
  EXPECT_EQ(XmlText(R"(a<b & "c" 'd'>)"), R"(a&lt;b &amp; "c" 'd'&gt;)");
  EXPECT_EQ(XmlAttribute("a\"b'\n\tc\r"), "a&quot;b&apos;&#10;&#9;c&#13;");
}

TEST(XmlText, WhatXmlCannotCarryBecomesTheReplacementCharacter) {
  const std::string replacement = "\xEF\xBF\xBD";
  EXPECT_EQ(XmlText(std::string("a\x01" "b", 3)), "a" + replacement + "b");     // control
  EXPECT_EQ(XmlText("a\xFF" "b"), "a" + replacement + "b");                      // not UTF-8
  EXPECT_EQ(XmlText("\xC0\xAF"), replacement + replacement);                     // overlong
  EXPECT_EQ(XmlText("\xED\xA0\x80"), replacement + replacement + replacement);  // surrogate
  EXPECT_EQ(XmlText("\xEF\xBF\xBE"), replacement + replacement + replacement);  // U+FFFE
  EXPECT_EQ(XmlText("gr\xC3\xBC\xC3\x9F" " \xF0\x9F\x94\xA7"),
            "gr\xC3\xBC\xC3\x9F" " \xF0\x9F\x94\xA7");  // UTF-8 passes
}

}  // namespace
}  // namespace gearrattle::cli
