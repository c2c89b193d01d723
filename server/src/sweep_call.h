// Sweep's call, for either engine: the plan's points shared among the service's workers
// by the sweep executor (sweep_executor.h), each solved by the engine and written to the
// stream in the order they finish, with `completed` rising by one per message.
//
// An engine (sweep_call.cc's gear pair, system_sweep_call.cc's system) provides its Plan,
// MakePlan(request) (throwing what is wrong with the request, the service's limits
// included), and Solve(inputs, cancel, &point, &next_start): the point's message filled in
// (a result, or the violations of inputs its model rejects) and the start continuation
// carries to the next point; false when the point was cancelled.
#pragma once

#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "src/calls.h"
#include "src/request_log.h"
#include "src/service_context.h"
#include "src/status.h"
#include "src/stream_writer.h"
#include "src/sweep_executor.h"

namespace gearrattle::server {

template <class Engine>
class SweepCall final : public StreamWriter<v1::SweepPoint>,
                        private BasicSweepExecutor<typename Engine::Plan>::Call {
  using Plan = typename Engine::Plan;
  using Executor = BasicSweepExecutor<Plan>;
  // Points are small (a few hundred bytes); a few per helper keeps them flowing.
  static constexpr std::size_t kQueuedPoints = 16;

 public:
  SweepCall(ServiceContext* service, const v1::SweepRequest& request)
      // One message more than points reserve room for: a slot goes back in OnWriteDone
      // just before StreamWriter pops its message, so a write never waits for the client.
      : StreamWriter<v1::SweepPoint>(&service->tracker, kQueuedPoints + 1),
        service_(service),
        engine_(service),
        log_("Sweep", service->metrics) {
    if (!this->admitted()) {
      Complete(DrainingStatus());
      return;
    }
    try {
      plan_.emplace(engine_.MakePlan(request));
      total_ = plan_->selected_size();
    } catch (...) {
      Complete(ToGrpcStatus(std::current_exception()));
      return;
    }
    const int max_helpers =
        service_->max_sweep_threads > 0 ? service_->max_sweep_threads : service_->pool.threads();
    executor_.emplace(&*plan_, &service_->pool, max_helpers, kQueuedPoints,
                      static_cast<typename Executor::Call*>(this));
    if (!executor_->Start()) Complete(PoolFullStatus());
  }

  // Each message written gives back the room its point reserved. First, since the base
  // class may finish the call, after which this object may be gone.
  void OnWriteDone(bool ok) override {
    executor_->ReleaseRoom();
    StreamWriter<v1::SweepPoint>::OnWriteDone(ok);
  }

 private:
  using Outcome = typename Executor::Call::Outcome;

  bool cancelled() const override { return StreamWriter<v1::SweepPoint>::cancelled(); }

  Outcome SolveAndWrite(const typename Plan::PointInputs& inputs) override {
    v1::SweepPoint point;
    point.set_total(total_);
    Outcome outcome;
    if (!engine_.Solve(inputs, &this->cancel_token(), &point, &outcome.next_start)) {
      return outcome;  // cancelled: nothing written
    }
    outcome.written = Send(std::move(point));
    return outcome;
  }

  // Writes in stream order, so that `completed` rises by one per message. Never waits:
  // the point holds room in the queue.
  bool Send(v1::SweepPoint point) {
    std::lock_guard lock(order_mutex_);
    point.set_completed(++completed_);
    if (point.cache_hit()) ++cache_hits_;
    return this->Write(std::move(point));
  }

  void Finished(std::exception_ptr error) override {
    grpc::Status status;
    if (error) {
      status = ToGrpcStatus(error);
    } else if (StreamWriter<v1::SweepPoint>::cancelled()) {
      status = grpc::Status(grpc::StatusCode::CANCELLED, "the sweep was cancelled");
    }
    log_.set_cache(std::to_string(cache_hits_) + "/" + std::to_string(completed_));
    log_.set_detail(std::string(Engine::kName) + "points=" + std::to_string(completed_) + "/" +
                    std::to_string(total_));
    Complete(std::move(status));
  }

  // The last access to this object: it may be deleted as soon as Finish runs.
  void Complete(grpc::Status status) {
    log_.Write(status);
    this->FinishWhenWritten(std::move(status));
  }

  ServiceContext* const service_;
  Engine engine_;
  RequestLog log_;
  std::optional<Plan> plan_;
  std::optional<Executor> executor_;
  std::uint64_t total_ = 0;
  std::mutex order_mutex_;
  std::uint64_t completed_ = 0;  // guarded by order_mutex_
  std::uint64_t cache_hits_ = 0;
};

}  // namespace gearrattle::server
