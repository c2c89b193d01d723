// Knows every call in flight, so that shutdown can drain them: refuse new calls
// (UNAVAILABLE), wait for the running ones up to a deadline, then cancel the rest.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <unordered_set>
#include <utility>

namespace gearrattle::server {

class TrackedCall;

class CallTracker {
 public:
  // Registers `call`; false when draining (the call must then answer UNAVAILABLE).
  bool Begin(TrackedCall* call);
  void End(TrackedCall* call);

  void StartDraining();
  bool draining() const;
  // True when no call is left before `timeout` passes.
  bool WaitUntilIdle(std::chrono::steady_clock::duration timeout);
  // Runs every registered call's cancel function (under the lock, so that no call can
  // leave and be deleted meanwhile).
  void CancelAll();
  std::size_t active() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::unordered_set<TrackedCall*> calls_;
  bool draining_ = false;
};

// A call's membership in the tracker: Begin on construction, End on Release().
//
// `cancel` stops the call's computation (it then finishes with CANCELLED). It is a
// plain function rather than a virtual method of the reactor because the tracker can
// invoke it while the reactor is still being constructed, when virtual dispatch would
// race with the constructor setting the vtable. It must only touch what exists before
// the TrackedCall itself is constructed.
//
// A reactor calls Release() first thing in OnDone, before `delete this`, so that the
// tracker cannot reach a call whose destruction has begun; the destructor releases too,
// for calls that never reach OnDone.
class TrackedCall {
 public:
  TrackedCall(CallTracker* tracker, std::function<void()> cancel)
      : tracker_(tracker), cancel_(std::move(cancel)), admitted_(tracker->Begin(this)) {}
  ~TrackedCall() { Release(); }
  TrackedCall(const TrackedCall&) = delete;
  TrackedCall& operator=(const TrackedCall&) = delete;

  void Release() {
    if (admitted_ && !released_) tracker_->End(this);
    released_ = true;
  }
  bool admitted() const { return admitted_; }

 private:
  friend class CallTracker;

  CallTracker* const tracker_;
  const std::function<void()> cancel_;
  const bool admitted_;
  bool released_ = false;
};

}  // namespace gearrattle::server
