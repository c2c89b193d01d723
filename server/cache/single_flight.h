// Concurrent identical requests compute once: the first caller for a key computes,
// later callers for the same key wait for its result.
#pragma once

#include <functional>
#include <string>

namespace gearrattle::server {

struct CachedValue {
  std::string value;
  bool cache_hit = false;   // served from the cache (or from another caller's computation)
  bool computed = false;    // this call ran the computation
};

class CacheBackend;

// Looks `key` up in `backend`; on a miss runs `compute` once for all concurrent callers of
// the key. compute returns the value and whether it may be stored (failures and
// non-converged results are not). Exceptions from compute propagate to every waiter.
class SingleFlightCache {
 public:
  explicit SingleFlightCache(CacheBackend* backend);
  ~SingleFlightCache();
  SingleFlightCache(const SingleFlightCache&) = delete;
  SingleFlightCache& operator=(const SingleFlightCache&) = delete;

  struct Computed {
    std::string value;
    bool cacheable = false;
  };
  CachedValue GetOrCompute(const std::string& key, const std::function<Computed()>& compute);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace gearrattle::server
