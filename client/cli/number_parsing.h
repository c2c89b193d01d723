// Strict parsing of numbers from flags and files: the whole text must be a finite number,
// and a failure names the field and the text (CLI11's own conversion message does not say
// what is allowed, and std::stod accepts "12abc").
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gearrattle::cli {

// A finite double ("-600", "1e-5", "+.5"); throws UsageError otherwise.
double ParseFiniteDouble(std::string_view field, std::string_view text);

// A whole number in the range of int; throws UsageError otherwise.
int ParseInt(std::string_view field, std::string_view text);

// "a,b,c" -> {a, b, c}; spaces around items are ignored, empty items are errors.
std::vector<double> ParseDoubleList(std::string_view field, std::string_view text);

// Doubles printed so that they read back to the same bits (shortest round-trip form).
std::string FormatDouble(double value);

}  // namespace gearrattle::cli
