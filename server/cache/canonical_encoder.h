// Byte encoding for cache keys. Fixed-width little-endian integers, IEEE-754 bit
// patterns and length-prefixed strings, so that the bytes depend only on the values
// appended and their order, never on the host, the compiler or a serialization library.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace gearrattle::server::internal {

class CanonicalEncoder {
 public:
  // Eight bytes, least significant first, whatever the host's byte order.
  void AppendUint64(std::uint64_t value);
  // Two's complement in the same eight bytes.
  void AppendInt64(std::int64_t value);
  // The bit pattern of a finite double with -0.0 folded to +0.0: the two compare equal
  // and every computation here treats them alike, so they must share a key. NaN and
  // infinities have no place in a key (requests are validated before they get here);
  // meeting one throws core::InvalidInputError naming `field`.
  void AppendDouble(std::string_view field, double value);
  // Length (as AppendUint64) then the bytes, so that ("ab", "c") and ("a", "bc") differ.
  void AppendString(std::string_view value);

  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

}  // namespace gearrattle::server::internal
