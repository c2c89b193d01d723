#include "src/steady_value.h"

#include <cstdint>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

constexpr std::string_view kMagic = "GRSV1";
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

std::string SteadyValue::Encode(const core::SteadyStateResult& result) {
  v1::SteadyResult summary;
  ToProto(result, &summary);
  v1::OrbitDetail detail;
  ToProto(result, /*with_samples=*/false, &detail);
  v1::SampleColumns samples;
  AppendSamples(result.orbit, 0, result.orbit.size(), ChannelSelection{}, &samples);
  const std::string sections[3] = {summary.SerializeAsString(), detail.SerializeAsString(),
                                   samples.SerializeAsString()};
  std::string bytes(kMagic);
  for (const std::string& section : sections) AppendSize(section.size(), &bytes);
  for (const std::string& section : sections) bytes += section;
  return bytes;
}

std::optional<SteadyValue> SteadyValue::Decode(std::string bytes) {
  if (bytes.size() < kHeaderSize || std::string_view(bytes).substr(0, kMagic.size()) != kMagic) {
    return std::nullopt;
  }
  const std::uint64_t sizes[3] = {ReadSize(bytes, kMagic.size()), ReadSize(bytes, kMagic.size() + 4),
                                  ReadSize(bytes, kMagic.size() + 8)};
  if (kHeaderSize + sizes[0] + sizes[1] + sizes[2] != bytes.size()) return std::nullopt;
  SteadyValue value(std::move(bytes));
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
