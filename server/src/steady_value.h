// The stored form of a steady-state result: three serialized messages behind a header of
// their sizes, so that a reader parses only what it uses. A sweep point needs the
// SteadyResult alone (a few hundred bytes); a SteadyState call adds the orbit's
// envelopes and events, and the orbit samples (about 100 kB at the default density)
// only when asked for them. Backends store it as an opaque string under the key.
//
// Layout (the section sizes as 4-byte little-endian integers):
//   "GRSV1" | size(result) | size(detail) | size(samples) | result | detail | samples
// with result a v1::SteadyResult, detail a v1::OrbitDetail without samples, samples a
// v1::SampleColumns.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "gearrattle/steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::server {

class SteadyValue {
 public:
  SteadyValue() = default;  // empty: parses as nothing
  static std::string Encode(const core::SteadyStateResult& result);
  // nullopt when `bytes` is not a value of this layout (truncated, another format).
  static std::optional<SteadyValue> Decode(std::string bytes);

  // False when a section does not parse.
  bool ParseResult(v1::SteadyResult* out) const;
  bool ParseDetail(bool with_samples, v1::OrbitDetail* out) const;

  std::size_t size() const { return bytes_.size(); }

 private:
  explicit SteadyValue(std::string bytes) : bytes_(std::move(bytes)) {}

  std::string bytes_;
  std::string_view result_, detail_, samples_;  // views into bytes_
};

}  // namespace gearrattle::server
