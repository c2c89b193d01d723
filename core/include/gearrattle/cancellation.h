// A cooperative cancellation flag. Every long loop in the library polls it; a
// cancelled computation returns promptly with a "cancelled" outcome in its summary.
#pragma once

#include <atomic>

namespace gearrattle::core {

class CancellationToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool IsCancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// Null-safe poll, so that the token stays optional everywhere.
inline bool IsCancelled(const CancellationToken* token) {
  return token != nullptr && token->IsCancelled();
}

}  // namespace gearrattle::core
