#include "src/steady_value.h"

#include <cstdint>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

constexpr std::string_view kMagic = "GRSV1";
constexpr std::string_view kMetricsMagic = "GRSM1";  // the same layout, metrics only
static_assert(kMetricsMagic.size() == kMagic.size());
constexpr std::size_t kHeaderSize = kMagic.size() + 3 * sizeof(std::uint32_t);

void AppendSize(std::size_t size, std::string* out) {
  const auto value = static_cast<std::uint32_t>(size);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xffu));
}

std::uint32_t ReadSize(std::string_view bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) {
    value |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  }
  return value;
}

}  // namespace

std::string SteadyValue::Encode(const core::SteadyStateResult& result, bool whole) {
  v1::SteadyResult summary;
  ToProto(result, &summary);
  v1::OrbitDetail detail;
  v1::SampleColumns samples;
  if (whole) {
    ToProto(result, /*with_samples=*/false, &detail);
    AppendSamples(result.orbit, 0, result.orbit.size(), ChannelSelection{}, &samples);
  }
  const std::string sections[3] = {summary.SerializeAsString(), detail.SerializeAsString(),
                                   samples.SerializeAsString()};
  std::string bytes(whole ? kMagic : kMetricsMagic);
  for (const std::string& section : sections) AppendSize(section.size(), &bytes);
  for (const std::string& section : sections) bytes += section;
  return bytes;
}

std::optional<SteadyValue> SteadyValue::Decode(std::string bytes) {
  const std::string_view magic = std::string_view(bytes).substr(0, kMagic.size());
  if (bytes.size() < kHeaderSize || (magic != kMagic && magic != kMetricsMagic)) {
    return std::nullopt;
  }
  const bool whole = magic == kMagic;
  const std::uint64_t sizes[3] = {ReadSize(bytes, kMagic.size()), ReadSize(bytes, kMagic.size() + 4),
                                  ReadSize(bytes, kMagic.size() + 8)};
  if (kHeaderSize + sizes[0] + sizes[1] + sizes[2] != bytes.size()) return std::nullopt;
  SteadyValue value(std::move(bytes));
  value.whole_ = whole;
  const std::string_view all(value.bytes_);
  value.result_ = all.substr(kHeaderSize, sizes[0]);
  value.detail_ = all.substr(kHeaderSize + sizes[0], sizes[1]);
  value.samples_ = all.substr(kHeaderSize + sizes[0] + sizes[1], sizes[2]);
  return value;
}

bool SteadyValue::ParseResult(v1::SteadyResult* out) const {
  return out->ParseFromArray(result_.data(), static_cast<int>(result_.size()));
}

bool SteadyValue::ParseDetail(bool with_samples, v1::OrbitDetail* out) const {
  if (!out->ParseFromArray(detail_.data(), static_cast<int>(detail_.size()))) return false;
  return !with_samples || out->mutable_samples()->ParseFromArray(
                              samples_.data(), static_cast<int>(samples_.size()));
}

}  // namespace gearrattle::server
