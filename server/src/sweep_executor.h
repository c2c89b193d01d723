// Runs the work of a sweep plan (core::SweepPlan for a gear pair, core::SystemSweepPlan
// for a system: the same layout and walk) on the service's worker pool, for a call that
// streams every point: the executor decides who computes what and when, the
// call solves and writes each point.
//
// Parallelism: the call takes one pool slot like any other (the owner) and then borrows
// workers that are idle at that moment (WorkerPool::TrySubmitIfIdle), up to
// max_helpers, re-checking after each work item. A borrowed worker goes back as soon as
// another call waits for one, after its current point; in the middle of a continuation
// line it hands the rest of the line (and the state to start it from, which the plan's
// Walk returns) back to the call. A big sweep thus uses a quiet server fully but never
// queues ahead of, or holds workers away from, other calls.
//
// A slow or stalled client: only the owner ever waits for the client. Every point
// reserves room in the outgoing queue before it is computed, so a write never blocks;
// the owner waits for room, a borrowed worker that finds none goes back (handing back
// the rest of its line). The owner stays until the borrowed workers are gone, since it
// must pick up whatever they hand back. So a client that stops reading holds one
// worker, the one its call was admitted with, until its deadline or cancellation (or
// keepalive noticing a dead peer) ends the call.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <vector>

#include "gearrattle/sweep_plan.h"
#include "gearrattle/system_sweep_plan.h"
#include "src/worker_pool.h"

namespace gearrattle::server {

// Plan: its Start (what continuation carries), WorkItem, PointInputs, Proceed, work()
// and Walk(item, solve, proceed), as core::SweepPlan's.
template <class Plan>
class BasicSweepExecutor {
 public:
  using WorkItem = typename Plan::WorkItem;

  // What the executor needs from its call.
  class Call {
   public:
    virtual ~Call() = default;
    virtual bool cancelled() const = 0;
    // Solves the point and writes it into the room reserved for it. `written` false
    // (the point was cancelled, or the stream broke) gives the room back and stops the
    // helper. Exceptions fail the sweep.
    struct Outcome {
      bool written = false;
      std::optional<typename Plan::Start> next_start;  // for continuation
    };
    virtual Outcome SolveAndWrite(const typename Plan::PointInputs& point) = 0;
    // Called once, by the last helper to leave, with the first exception a point threw
    // (null if none). The executor is not touched afterwards.
    virtual void Finished(std::exception_ptr error) = 0;
  };

  // `room` is how many points may be computed or queued ahead of the client.
  BasicSweepExecutor(const Plan* plan, WorkerPool* pool, int max_helpers, std::size_t room,
                     Call* call);

  // Starts the owner on the pool; false (nothing started) when the pool is full.
  bool Start();
  // A point's message was written to the client: its room goes back.
  void ReleaseRoom();

 private:
  void RunHelper(bool borrowed);
  bool RunItem(const WorkItem& item, bool borrowed);
  std::optional<WorkItem> TakeItem();
  void HandBack(const WorkItem& item);
  bool HasHandedBack();
  void Recruit();
  bool HasRoom() const { return room_used_.load() < room_; }
  bool TryReserveRoom();
  bool ReserveRoomOrWait();
  template <typename Ready>
  void WaitForOwnerEvent(Ready ready);
  void NotifyOwner();
  // A broken stream cancels the call (StreamWriter), so it shows here too.
  bool stopping() const { return call_->cancelled() || failed_.load(); }

  const Plan* const plan_;
  WorkerPool* const pool_;
  const int max_helpers_;
  const std::size_t room_;
  Call* const call_;

  std::atomic<std::size_t> next_item_{0};
  std::mutex items_mutex_;
  std::vector<WorkItem> handed_back_;  // guarded by items_mutex_
  std::atomic<int> active_helpers_{0};
  std::atomic<std::size_t> room_used_{0};  // points computing or queued for the client
  std::mutex owner_mutex_;                 // for owner_wake_ only
  std::condition_variable owner_wake_;     // room, or a borrowed helper leaving
  std::atomic<bool> failed_{false};        // a point threw
  std::mutex error_mutex_;
  std::exception_ptr first_error_;  // guarded by error_mutex_ until the last helper
};

using SweepExecutor = BasicSweepExecutor<core::SweepPlan>;
using SystemSweepExecutor = BasicSweepExecutor<core::SystemSweepPlan>;

}  // namespace gearrattle::server
