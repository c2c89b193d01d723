#include "cache/cache_counters.h"

namespace gearrattle::server {

std::string CacheTierName(std::string_view describe) {
  std::size_t length = 0;
  while (length < describe.size()) {
    const char c = describe[length];
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) break;
    ++length;
  }
  return length == 0 ? std::string("unknown") : std::string(describe.substr(0, length));
}

}  // namespace gearrattle::server
