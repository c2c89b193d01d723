#include "cache/single_flight.h"

#include <exception>
#include <future>
#include <mutex>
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

// Ends a computing caller's flight on every path out of GetOrCompute. It runs after
// the value has been stored, so that a caller arriving in between finds either the
// flight or the stored value, never neither (which would compute a second time).
class FlightRelease {
 public:
  FlightRelease(std::mutex* mutex,
                std::unordered_map<std::string, std::shared_future<std::string>>* in_flight,
                const std::string* key)
      : mutex_(mutex), in_flight_(in_flight), key_(key) {}
  ~FlightRelease() {
    std::lock_guard<std::mutex> lock(*mutex_);
    in_flight_->erase(*key_);
  }
  FlightRelease(const FlightRelease&) = delete;
  FlightRelease& operator=(const FlightRelease&) = delete;

 private:
  std::mutex* mutex_;
  std::unordered_map<std::string, std::shared_future<std::string>>* in_flight_;
  const std::string* key_;
};

}  // namespace

SingleFlightCache::SingleFlightCache(CacheBackend* backend)
    : impl_(std::make_unique<Impl>(backend)) {
  if (backend == nullptr) throw std::invalid_argument("SingleFlightCache: backend is null");
}

SingleFlightCache::~SingleFlightCache() = default;

CachedValue SingleFlightCache::GetOrCompute(const std::string& key,
                                            const std::function<Computed()>& compute) {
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
    result.value = flight.get();  // rethrows the computing caller's exception
    result.shared = true;
    return result;
  }

  // This caller computes.
  const FlightRelease release(&impl_->mutex, &impl_->in_flight, &key);
  bool fulfilled = false;
  try {
    // Another caller may have finished and stored the value between the miss above
    // and taking the flight.
    if (std::optional<std::string> stored = impl_->backend->Get(key)) {
      promise.set_value(*stored);
      fulfilled = true;
      result.value = std::move(*stored);
      result.cache_hit = true;
      return result;
    }
    Computed computed = compute();
    // Waiters go on before the (possibly slow) write; late arrivals still find the
    // flight until `release` runs, and it then holds a ready value.
    promise.set_value(computed.value);
    fulfilled = true;
    if (computed.cacheable) impl_->backend->Put(key, computed.value);
    result.value = std::move(computed.value);
    result.computed = true;
    return result;
  } catch (...) {
    if (!fulfilled) promise.set_exception(std::current_exception());
    throw;
  }
}

}  // namespace gearrattle::server
