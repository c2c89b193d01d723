// Aligned plain-text tables for the human-readable outputs (steady, sweep, check, describe).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace gearrattle::cli {

class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  bool empty() const { return rows_.empty(); }
  // Columns padded to their widest cell, separated by two spaces, a rule under the header.
  void Print(std::ostream& out) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// A number for people: `significant` digits, %g style ("6.80011e-05").
std::string FormatForReading(double value, int significant = 6);

}  // namespace gearrattle::cli
