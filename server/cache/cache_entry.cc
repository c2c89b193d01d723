#include "cache/cache_entry.h"

#include <charconv>
#include <system_error>

#include "cache/cache_key.h"
#include "gearrattle/version.h"

namespace gearrattle::server {
namespace {

constexpr std::string_view kSealTag = "gearrattle-entry ";

// Splits off the text before the next '\n' of *rest; nullopt when there is none.
std::optional<std::string_view> TakeLine(std::string_view* rest) {
  const std::size_t end = rest->find('\n');
  if (end == std::string_view::npos) return std::nullopt;
  const std::string_view line = rest->substr(0, end);
  rest->remove_prefix(end + 1);
  return line;
}

}  // namespace

std::string CacheEntryModelVersion() {
  return std::string(core::kModelVersion) + "/" + std::string(core::kSolverVersion);
}

std::string CacheEntryProblem(std::int64_t schema, std::string_view model_version,
                              std::string_view checksum, std::string_view value) {
  if (schema != kCacheEntrySchemaVersion) {
    return "schema " + std::to_string(schema) + ", expected " +
           std::to_string(kCacheEntrySchemaVersion);
  }
  if (model_version != CacheEntryModelVersion()) {
    return "model version \"" + std::string(model_version) + "\", expected \"" +
           CacheEntryModelVersion() + "\"";
  }
  if (checksum != Sha256Hex(value)) return "checksum mismatch (corrupt value)";
  return {};
}

std::string SealCacheEntry(std::string_view value) {
  std::string sealed(kSealTag);
  sealed += std::to_string(kCacheEntrySchemaVersion) + "\n" + CacheEntryModelVersion() + "\n" +
            Sha256Hex(value) + "\n";
  sealed += value;
  return sealed;
}

std::optional<std::string> OpenCacheEntry(std::string_view sealed, std::string* problem) {
  std::string_view rest = sealed;
  const auto malformed = [&]() -> std::optional<std::string> {
    *problem = "not a sealed cache entry (" + std::to_string(sealed.size()) + " bytes)";
    return std::nullopt;
  };
  if (!rest.starts_with(kSealTag)) return malformed();
  rest.remove_prefix(kSealTag.size());
  const std::optional<std::string_view> schema_text = TakeLine(&rest);
  const std::optional<std::string_view> model_version = TakeLine(&rest);
  const std::optional<std::string_view> checksum = TakeLine(&rest);
  if (!schema_text || !model_version || !checksum) return malformed();
  std::int64_t schema = 0;
  const auto [end, error] =
      std::from_chars(schema_text->data(), schema_text->data() + schema_text->size(), schema);
  if (error != std::errc() || end != schema_text->data() + schema_text->size()) {
    return malformed();
  }
  *problem = CacheEntryProblem(schema, *model_version, *checksum, rest);
  if (!problem->empty()) return std::nullopt;
  return std::string(rest);
}

}  // namespace gearrattle::server
