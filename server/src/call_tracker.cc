#include "src/call_tracker.h"

namespace gearrattle::server {

bool CallTracker::Begin(TrackedCall* call) {
  std::lock_guard lock(mutex_);
  if (draining_) return false;
  calls_.insert(call);
  return true;
}

void CallTracker::End(TrackedCall* call) {
  std::lock_guard lock(mutex_);
  calls_.erase(call);
  if (calls_.empty()) idle_.notify_all();
}

void CallTracker::StartDraining() {
  std::lock_guard lock(mutex_);
  draining_ = true;
}

bool CallTracker::draining() const {
  std::lock_guard lock(mutex_);
  return draining_;
}

bool CallTracker::WaitUntilIdle(std::chrono::steady_clock::duration timeout) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, timeout, [this] { return calls_.empty(); });
}

void CallTracker::CancelAll() {
  std::lock_guard lock(mutex_);
  for (TrackedCall* call : calls_) call->cancel_();
}

std::size_t CallTracker::active() const {
  std::lock_guard lock(mutex_);
  return calls_.size();
}

}  // namespace gearrattle::server
