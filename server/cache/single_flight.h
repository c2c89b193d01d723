// Concurrent identical requests compute once: the first caller for a key computes,
// later callers for the same key wait for its result.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "gearrattle/cancellation.h"

namespace gearrattle::server {

// How a call to GetOrCompute got its value. Exactly one of the four is true.
struct CachedValue {
  std::string value;
  // Read from the backend.
  bool cache_hit = false;
  // This call ran the computation.
  bool computed = false;
  // Waited for the computation of a concurrent caller of the same key. Reported apart
  // from cache_hit (which stays false) because the value was not served by the cache:
  // it may even be one the cache refused to keep (not cacheable).
  bool shared = false;
  // Gave up waiting for a concurrent caller's computation because this caller's own
  // token fired; `value` is empty. The computation goes on for its owner.
  bool cancelled = false;
};

class CacheBackend;

// Looks `key` up in `backend`; on a miss runs `compute` once for all concurrent callers of
// the key. compute returns the value and whether it may be stored (failures and
// non-converged results are not). Exceptions from compute propagate to every waiter.
//
// Every caller of a key in flight receives the computing caller's result, including a
// non-cacheable one: if compute can return something that depends on its caller (a
// cancellation of that caller's request, say), the caller must not use it for its own
// request and should call again, which then computes anew.
//
// A waiting caller stops waiting when its own `cancel` token fires (polled every 10 ms or
// so) and returns at once with `cancelled`: its request may have a much shorter deadline
// than the computing caller's, and its thread is wanted elsewhere. The computing caller
// polls its token only through `compute`.
//
// After a computation ends, successfully or not, the key is released: a later call
// reads the stored value or, if nothing was stored (not cacheable, or an exception),
// computes again. A non-cacheable result or an exception is published only after the
// release, so that a waiter calling again never finds the same finished computation.
// Thread-safe; destroy only when no call is in progress.
class SingleFlightCache {
 public:
  // `backend` (not owned, not null) must outlive this object.
  explicit SingleFlightCache(CacheBackend* backend);
  ~SingleFlightCache();
  SingleFlightCache(const SingleFlightCache&) = delete;
  SingleFlightCache& operator=(const SingleFlightCache&) = delete;

  struct Computed {
    std::string value;
    bool cacheable = false;
  };
  CachedValue GetOrCompute(const std::string& key, const std::function<Computed()>& compute,
                           const core::CancellationToken* cancel = nullptr);

  // Stores a value computed outside GetOrCompute (a caller that gave up on sharing),
  // replacing what the backend holds for `key`.
  void Put(const std::string& key, const std::string& value);

  // The backend's value for `key` if it has it in memory (CacheBackend::GetIfInMemory):
  // what a gRPC thread may look up without handing the call to a worker.
  std::optional<std::string> GetIfInMemory(const std::string& key);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gearrattle::server
