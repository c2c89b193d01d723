#include "src/sweep_executor.h"

#include <chrono>

namespace gearrattle::server {
namespace {

// How often a worker waiting for the owner's conditions (room in the stream, borrowed
// workers leaving) looks at the cancellation token, which nothing notifies it of.
constexpr auto kWaitPoll = std::chrono::milliseconds(10);

}  // namespace

template <class Plan>
BasicSweepExecutor<Plan>::BasicSweepExecutor(const Plan* plan, WorkerPool* pool, int max_helpers,
                                             std::size_t room, Call* call)
    : plan_(plan), pool_(pool), max_helpers_(max_helpers), room_(room), call_(call) {}

template <class Plan>
bool BasicSweepExecutor<Plan>::Start() {
  active_helpers_ = 1;
  return pool_->TrySubmit([this] { RunHelper(/*borrowed=*/false); });
}

// Each helper takes work items until none is left, then leaves; a borrowed one also
// leaves when other calls wait for a worker or the stream has no room. The owner stays
// while borrowed helpers run (they may hand work back) and is then the last one out,
// unless the call failed or was cancelled. The last one out finishes the call.
template <class Plan>
void BasicSweepExecutor<Plan>::RunHelper(bool borrowed) {
  for (;;) {
    if (stopping()) break;
    if (borrowed && (pool_->HasWaitingTasks() || !HasRoom())) break;
    // Read before looking for work: only borrowed helpers hand work back, and they do
    // it before they leave, so once the owner is alone nothing more can come back.
    const bool alone = !borrowed && active_helpers_.load() == 1;
    std::optional<WorkItem> item = TakeItem();
    if (!item) {
      if (borrowed || alone) break;
      // Until work comes back or the borrowed helpers are gone. A helper notifies
      // before it leaves (see below), so the last one's departure is seen by the
      // poll: the end of a sweep may come up to kWaitPoll late.
      WaitForOwnerEvent([this] { return HasHandedBack() || active_helpers_.load() == 1; });
      continue;
    }
    Recruit();
    try {
      if (!RunItem(*item, borrowed)) break;
    } catch (...) {
      std::lock_guard lock(error_mutex_);
      if (!first_error_) first_error_ = std::current_exception();
      failed_ = true;
    }
  }
  // Before the count drops: once it has, the owner (or the last one out) may finish
  // the call and the executor may be gone.
  if (borrowed) NotifyOwner();
  if (active_helpers_.fetch_sub(1) == 1) {
    std::exception_ptr error;
    {
      std::lock_guard lock(error_mutex_);
      error = first_error_;
    }
    call_->Finished(error);
  }
}

// Walks `item`. False when the helper is to leave: the call is cancelled or failed, the
// stream is broken, a point was not written, or a borrowed helper handed the rest of
// the item back (no room in the stream, or another call waits for a worker).
template <class Plan>
bool BasicSweepExecutor<Plan>::RunItem(const WorkItem& item, bool borrowed) {
  bool halted = false;  // a point was not written: leave after it
  const typename Plan::Proceed proceed = [&] {
    if (halted || stopping()) return false;
    if (borrowed) return !pool_->HasWaitingTasks() && TryReserveRoom();
    return ReserveRoomOrWait();
  };
  const typename Plan::PointSolver solve =
      [&](const typename Plan::PointInputs& point) -> std::optional<typename Plan::Start> {
    typename Call::Outcome outcome;
    try {
      outcome = call_->SolveAndWrite(point);
    } catch (...) {
      ReleaseRoom();
      throw;
    }
    if (!outcome.written) {
      ReleaseRoom();
      halted = true;
    }
    return outcome.next_start;
  };
  const std::optional<WorkItem> rest = plan_->Walk(item, solve, proceed);
  if (!rest.has_value()) return true;
  if (borrowed && !halted && !stopping()) HandBack(*rest);
  return false;
}

// Work handed back comes first: it is the rest of a line someone started.
template <class Plan>
std::optional<typename BasicSweepExecutor<Plan>::WorkItem> BasicSweepExecutor<Plan>::TakeItem() {
  {
    std::lock_guard lock(items_mutex_);
    if (!handed_back_.empty()) {
      const WorkItem item = handed_back_.back();
      handed_back_.pop_back();
      return item;
    }
  }
  const std::size_t index = next_item_.fetch_add(1);
  if (index >= plan_->work().size()) return std::nullopt;
  return plan_->work()[index];
}

template <class Plan>
void BasicSweepExecutor<Plan>::HandBack(const WorkItem& item) {
  std::lock_guard lock(items_mutex_);
  handed_back_.push_back(item);
}

template <class Plan>
bool BasicSweepExecutor<Plan>::HasHandedBack() {
  std::lock_guard lock(items_mutex_);
  return !handed_back_.empty();
}

// Borrows one more idle worker while there is work nobody has taken and room in the
// stream for it to write to.
template <class Plan>
void BasicSweepExecutor<Plan>::Recruit() {
  if (next_item_.load() >= plan_->work().size() || !HasRoom()) return;
  if (active_helpers_.fetch_add(1) >= max_helpers_ ||
      !pool_->TrySubmitIfIdle([this] { RunHelper(/*borrowed=*/true); })) {
    // The caller is a helper itself, so the count cannot reach zero here.
    active_helpers_.fetch_sub(1);
  }
}

template <class Plan>
bool BasicSweepExecutor<Plan>::TryReserveRoom() {
  std::size_t used = room_used_.load();
  while (used < room_) {
    if (room_used_.compare_exchange_weak(used, used + 1)) return true;
  }
  return false;
}

// The owner's wait for the client: false once the call is cancelled or failed.
template <class Plan>
bool BasicSweepExecutor<Plan>::ReserveRoomOrWait() {
  for (;;) {
    if (stopping()) return false;
    if (TryReserveRoom()) return true;
    WaitForOwnerEvent([this] { return HasRoom(); });
  }
}

template <class Plan>
void BasicSweepExecutor<Plan>::ReleaseRoom() {
  room_used_.fetch_sub(1);
  NotifyOwner();
}

// The owner sleeps until `ready` holds (checked again on each notification) or for
// kWaitPoll at most, after which the caller looks at the cancellation token.
template <class Plan>
template <typename Ready>
void BasicSweepExecutor<Plan>::WaitForOwnerEvent(Ready ready) {
  std::unique_lock lock(owner_mutex_);
  owner_wake_.wait_for(lock, kWaitPoll, ready);
}

template <class Plan>
void BasicSweepExecutor<Plan>::NotifyOwner() {
  // Taking the mutex orders this after an owner that has checked its condition but not
  // yet started to wait, so the notification cannot fall between the two.
  { std::lock_guard lock(owner_mutex_); }
  owner_wake_.notify_all();
}

template class BasicSweepExecutor<core::SweepPlan>;
template class BasicSweepExecutor<core::SystemSweepPlan>;

}  // namespace gearrattle::server
