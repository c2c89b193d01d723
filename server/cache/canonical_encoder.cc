#include "cache/canonical_encoder.h"

#include <bit>
#include <cmath>

#include "gearrattle/input_error.h"

namespace gearrattle::server::internal {

void CanonicalEncoder::AppendUint64(std::uint64_t value) {
  for (int byte = 0; byte < 8; ++byte) {
    bytes_.push_back(static_cast<char>((value >> (8 * byte)) & 0xffu));
  }
}

void CanonicalEncoder::AppendInt64(std::int64_t value) {
  AppendUint64(static_cast<std::uint64_t>(value));
}

void CanonicalEncoder::AppendDouble(std::string_view field, double value) {
  if (!std::isfinite(value)) {
    throw core::InvalidInputError({core::FieldViolation{
        std::string(field), core::FormatDouble(value), "finite (it enters the cache key)"}});
  }
  // x + 0.0 would fold -0.0 as well, but only under the default rounding mode; the
  // comparison says what is meant.
  const double folded = value == 0.0 ? 0.0 : value;
  AppendUint64(std::bit_cast<std::uint64_t>(folded));
}

void CanonicalEncoder::AppendString(std::string_view value) {
  AppendUint64(value.size());
  bytes_.append(value);
}

}  // namespace gearrattle::server::internal
