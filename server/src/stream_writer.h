// The server-streaming half that Simulate and Sweep share: a ServerWriteReactor fed by
// a worker thread through a small bounded queue.
//
// Back-pressure: the producer (a pool thread) blocks in Write() while `capacity`
// messages are queued or in flight, and the next write starts from OnWriteDone, so a
// slow client slows the solver down instead of filling memory.
//
// Cancellation: OnCancel (client cancel, deadline, broken stream or server shutdown)
// raises the CancellationToken that the computation polls and wakes a blocked producer,
// whose Write() then returns false at once.
//
// Lifetime: the reactor deletes itself in OnDone, which gRPC calls only after Finish,
// having first left the CallTracker (so that CancelAll cannot reach it any more).
// Finish is called exactly once, from FinishWhenWritten(), which the producer calls as
// its very last access to the object (or from OnWriteDone, when writes were pending).
// So no worker can touch the reactor after it is gone.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

#include <grpcpp/grpcpp.h>

#include "gearrattle/cancellation.h"
#include "src/call_tracker.h"

namespace gearrattle::server {

template <typename Message>
class StreamWriter : public grpc::ServerWriteReactor<Message> {
 public:
  void OnWriteDone(bool ok) override {
    const Message* next = nullptr;
    std::optional<grpc::Status> finish;
    {
      std::lock_guard lock(mutex_);
      queue_.pop_front();
      write_in_flight_ = false;
      if (!ok) {
        // The stream is gone (the client left or the call was cancelled): stop computing.
        broken_ = true;
        cancel_.Cancel();
        queue_.clear();
      }
      if (!queue_.empty()) {
        write_in_flight_ = true;
        next = &queue_.front();  // deque references survive push_back
      } else if (finish_status_) {
        finish = std::move(*finish_status_);
        finish_status_.reset();
      }
    }
    room_.notify_all();
    if (next != nullptr) {
      this->StartWrite(next);
    } else if (finish) {
      this->Finish(std::move(*finish));
    }
  }

  void OnCancel() override { Cancel(); }

  void OnDone() override {
    tracked_.Release();
    delete this;
  }

 protected:
  // Registers with `tracker`; when it refuses (draining), admitted() is false and the
  // derived class must finish at once with UNAVAILABLE.
  StreamWriter(CallTracker* tracker, std::size_t capacity)
      : capacity_(capacity < 1 ? 1 : capacity), tracked_(tracker, [this] { Cancel(); }) {}

  bool admitted() const { return tracked_.admitted(); }
  const core::CancellationToken& cancel_token() const { return cancel_; }
  bool cancelled() const { return cancel_.IsCancelled(); }

  // Raises the token and wakes the producer. Non-virtual and touching only the members
  // above tracked_, so the tracker may call it from the moment it is registered.
  void Cancel() {
    {
      std::lock_guard lock(mutex_);
      broken_ = true;
      cancel_.Cancel();
      // The in-flight message (the front) must stay alive until its OnWriteDone.
      while (queue_.size() > (write_in_flight_ ? 1u : 0u)) queue_.pop_back();
    }
    room_.notify_all();
  }

  // Producer side: queues `message` for writing, blocking while the queue is full.
  // Returns false, dropping the message, once the call is cancelled or broken.
  bool Write(Message message) {
    const Message* start = nullptr;
    {
      std::unique_lock lock(mutex_);
      room_.wait(lock, [this] { return broken_ || queue_.size() < capacity_; });
      if (broken_) return false;
      queue_.push_back(std::move(message));
      if (!write_in_flight_) {
        write_in_flight_ = true;
        start = &queue_.front();
      }
    }
    // Outside the lock: gRPC may run OnWriteDone on another thread at once.
    if (start != nullptr) this->StartWrite(start);
    return true;
  }

  // Ends the call with `status` once the queued messages are written (all of them for
  // OK; a broken stream drops them). The caller must not touch the object afterwards.
  void FinishWhenWritten(grpc::Status status) {
    {
      std::lock_guard lock(mutex_);
      if (write_in_flight_) {
        finish_status_ = std::move(status);  // OnWriteDone finishes
        return;
      }
    }
    this->Finish(std::move(status));
  }

 private:
  const std::size_t capacity_;
  core::CancellationToken cancel_;
  std::mutex mutex_;
  std::condition_variable room_;
  std::deque<Message> queue_;  // the front is in flight when write_in_flight_
  bool write_in_flight_ = false;
  bool broken_ = false;
  std::optional<grpc::Status> finish_status_;
  TrackedCall tracked_;  // last: see Cancel(); released in OnDone
};

}  // namespace gearrattle::server
