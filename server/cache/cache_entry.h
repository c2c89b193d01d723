// The integrity checks of a stored cache entry, shared by the persistent backends: the
// schema of the entry, the code versions it was computed with and a checksum of its
// value. SQLite keeps the three in columns beside the value; backends that store one
// opaque string per key (Redis) seal them into the string with SealCacheEntry.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace gearrattle::server {

// Version of a stored entry: the table layout (SQLite), the sealed layout (Redis) and
// the meaning of their fields. Entries written under another version are dropped on read.
// 2: the value is a SteadyValue (src/steady_value.h), no longer a whole response.
// 3: its result carries the Floquet multipliers; Lyapunov values (v1::AttractorResult).
inline constexpr int kCacheEntrySchemaVersion = 3;

// The code versions an entry was computed with ("<model version>/<solver version>"),
// stored beside it and checked on read. The key already covers them; the check is
// there so that no mix-up of files or keys can ever serve a stale result.
std::string CacheEntryModelVersion();

// Why a stored entry must not be served ("checksum mismatch (corrupt value)", ...), or
// the empty string when its schema, model version and checksum (Sha256Hex of value) all
// match this build.
std::string CacheEntryProblem(std::int64_t schema, std::string_view model_version,
                              std::string_view checksum, std::string_view value);

// One string holding the value and its three checks:
//   "gearrattle-entry <schema>\n<model version>\n<checksum>\n" followed by the value.
std::string SealCacheEntry(std::string_view value);

// The value of a sealed entry, or nullopt with the reason in *problem when the string is
// not a well-formed sealed entry of this build or fails a check.
std::optional<std::string> OpenCacheEntry(std::string_view sealed, std::string* problem);

}  // namespace gearrattle::server
