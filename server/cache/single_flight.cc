#include "cache/single_flight.h"

#include <chrono>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "cache/cache.h"

namespace gearrattle::server {

struct SingleFlightCache::Impl {
  explicit Impl(CacheBackend* backend_in) : backend(backend_in) {}

  CacheBackend* const backend;
  std::mutex mutex;  // guards in_flight
  // The keys being computed, each with the future its waiters block on. A shared
  // future carries a value or an exception to any number of waiters.
  std::unordered_map<std::string, std::shared_future<std::string>> in_flight;
};

namespace {

// How often a waiting caller looks at its cancellation token: well inside the 50 ms
// in which a cancelled call must stop working.
constexpr auto kCancelPoll = std::chrono::milliseconds(10);

// Ends a computing caller's flight: explicitly where the order against publishing the
// result matters (see GetOrCompute), else on the way out. Release() is idempotent.
class FlightRelease {
 public:
  FlightRelease(std::mutex* mutex,
                std::unordered_map<std::string, std::shared_future<std::string>>* in_flight,
                const std::string* key)
      : mutex_(mutex), in_flight_(in_flight), key_(key) {}
  ~FlightRelease() { Release(); }
  FlightRelease(const FlightRelease&) = delete;
  FlightRelease& operator=(const FlightRelease&) = delete;

  void Release() {
    if (released_) return;
    std::lock_guard<std::mutex> lock(*mutex_);
    in_flight_->erase(*key_);
    released_ = true;
  }

 private:
  std::mutex* mutex_;
  std::unordered_map<std::string, std::shared_future<std::string>>* in_flight_;
  const std::string* key_;
  bool released_ = false;
};

}  // namespace

SingleFlightCache::SingleFlightCache(CacheBackend* backend)
    : impl_(std::make_unique<Impl>(backend)) {
  if (backend == nullptr) throw std::invalid_argument("SingleFlightCache: backend is null");
}

SingleFlightCache::~SingleFlightCache() = default;

CachedValue SingleFlightCache::GetOrCompute(const std::string& key,
                                            const std::function<Computed()>& compute,
                                            const core::CancellationToken* cancel) {
  CachedValue result;
  // The common case, a hit, takes no lock of ours.
  if (std::optional<std::string> stored = impl_->backend->Get(key)) {
    result.value = std::move(*stored);
    result.cache_hit = true;
    return result;
  }

  std::promise<std::string> promise;
  std::shared_future<std::string> flight;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    const auto found = impl_->in_flight.find(key);
    if (found != impl_->in_flight.end()) {
      flight = found->second;
    } else {
      impl_->in_flight.emplace(key, promise.get_future().share());
    }
  }
  if (flight.valid()) {
    // Wait in slices rather than in one get(): the owner may run for minutes more than
    // this caller's deadline allows, and a cancelled caller must free its thread.
    while (flight.wait_for(kCancelPoll) != std::future_status::ready) {
      if (core::IsCancelled(cancel)) {
        result.cancelled = true;
        return result;
      }
    }
    result.value = flight.get();  // rethrows the computing caller's exception
    result.shared = true;
    return result;
  }

  // This caller computes.
  FlightRelease release(&impl_->mutex, &impl_->in_flight, &key);
  bool fulfilled = false;
  try {
    // Another caller may have finished and stored the value between the miss above
    // and taking the flight.
    if (std::optional<std::string> stored = impl_->backend->Get(key)) {
      release.Release();  // a later caller reads the stored value
      promise.set_value(*stored);
      fulfilled = true;
      result.value = std::move(*stored);
      result.cache_hit = true;
      return result;
    }
    Computed computed = compute();
    if (computed.cacheable) {
      // Waiters go on before the (possibly slow) write. Until `release`, late arrivals
      // find the flight holding a ready value that is good for anyone; afterwards they
      // find the stored one, never neither (which would compute a second time).
      promise.set_value(computed.value);
      fulfilled = true;
      impl_->backend->Put(key, computed.value);
      release.Release();
    } else {
      // Released first: a value nobody keeps may be this caller's own (a cancellation
      // of its request), and a waiter that therefore calls again must start a new
      // flight, not wake up to this finished one once more.
      release.Release();
      promise.set_value(computed.value);
      fulfilled = true;
    }
    result.value = std::move(computed.value);
    result.computed = true;
    return result;
  } catch (...) {
    // The same for an exception: whoever calls again after it computes anew.
    release.Release();
    if (!fulfilled) promise.set_exception(std::current_exception());
    throw;
  }
}

void SingleFlightCache::Put(const std::string& key, const std::string& value) {
  impl_->backend->Put(key, value);
}

std::optional<std::string> SingleFlightCache::GetIfInMemory(const std::string& key) {
  return impl_->backend->GetIfInMemory(key);
}

}  // namespace gearrattle::server
