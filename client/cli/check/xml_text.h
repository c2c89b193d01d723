// Text as XML 1.0 can hold it, for the JUnit report: the five special characters
// escaped, and what XML 1.0 cannot carry at all (control characters other than tab,
// newline and carriage return, U+FFFE/U+FFFF, bytes that are not UTF-8) replaced by
// U+FFFD. Case names and server messages come from files and the network: anything.
#pragma once

#include <string>
#include <string_view>

namespace gearrattle::cli {

// For character data (between tags).
std::string XmlText(std::string_view text);

// For an attribute value in double quotes: also tab, newline and carriage return as
// character references, which attribute normalisation would otherwise turn into spaces.
std::string XmlAttribute(std::string_view text);

}  // namespace gearrattle::cli
