// gearrattle.v1.GearRattle on the gRPC callback API.
//
// Every RPC handler only converts and validates (cheap, bounded by the request size) and
// hands the computation to the service's WorkerPool; the streaming calls then write
// from OnWriteDone with back-pressure (stream_writer.h). The calls are in
// simulate_call.cc, steady_state_call.cc (SteadyState, PeriodicOrbit), sweep_call.cc,
// continue_call.cc, lyapunov_call.cc and bifurcation_call.cc.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "cache/cache.h"
#include "src/arena_allocator.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"
#include "src/service_context.h"

namespace gearrattle::server {

struct ServiceConfig {
  ServiceLimits limits;
  // Solver threads; 0 selects std::thread::hardware_concurrency().
  int workers = 0;
  // Calls that may wait for a worker beyond those running; more get RESOURCE_EXHAUSTED.
  std::size_t queue_capacity = 64;
  // Pool threads one sweep may occupy at a time (it only borrows idle ones beyond the
  // first); 0 selects all of them.
  int max_sweep_threads = 0;
  // Mixed into every cache key: changing it invalidates a shared cache.
  std::string cache_salt;
  // Not owned; must outlive the service. nullptr runs without a cache.
  CacheBackend* cache = nullptr;
  // Not owned; must outlive the service. nullptr: the service counts in metrics of its
  // own (see metrics()).
  ServerMetrics* metrics = nullptr;
};

class GearRattleService final : public gearrattle::v1::GearRattle::CallbackService {
 public:
  explicit GearRattleService(const ServiceConfig& config);
  // Joins the worker pool: the gRPC server must have been shut down before.
  ~GearRattleService() override;

  grpc::ServerWriteReactor<v1::SimulateResponse>* Simulate(
      grpc::CallbackServerContext* context, const v1::SimulateRequest* request) override;
  grpc::ServerUnaryReactor* SteadyState(grpc::CallbackServerContext* context,
                                        const v1::SteadyStateRequest* request,
                                        v1::SteadyStateResponse* response) override;
  grpc::ServerWriteReactor<v1::SweepPoint>* Sweep(grpc::CallbackServerContext* context,
                                                  const v1::SweepRequest* request) override;
  grpc::ServerUnaryReactor* Describe(grpc::CallbackServerContext* context,
                                     const v1::DescribeRequest* request,
                                     v1::DescribeResponse* response) override;
  grpc::ServerUnaryReactor* PeriodicOrbit(grpc::CallbackServerContext* context,
                                          const v1::PeriodicOrbitRequest* request,
                                          v1::SteadyStateResponse* response) override;
  grpc::ServerWriteReactor<v1::ContinueResponse>* Continue(
      grpc::CallbackServerContext* context, const v1::ContinueRequest* request) override;
  grpc::ServerUnaryReactor* Lyapunov(grpc::CallbackServerContext* context,
                                     const v1::LyapunovRequest* request,
                                     v1::LyapunovResponse* response) override;
  grpc::ServerUnaryReactor* Spectrum(grpc::CallbackServerContext* context,
                                     const v1::SpectrumRequest* request,
                                     v1::SpectrumResponse* response) override;
  grpc::ServerWriteReactor<v1::DiagramPoint>* Bifurcation(
      grpc::CallbackServerContext* context, const v1::BifurcationRequest* request) override;
  grpc::ServerWriteReactor<v1::GearboxResponse>* Gearbox(
      grpc::CallbackServerContext* context, const v1::GearboxRequest* request) override;

  // Shutdown, in this order: StartDraining (new calls get UNAVAILABLE),
  // WaitUntilIdle(grace), CancelAll (the rest finish CANCELLED within milliseconds).
  void StartDraining();
  bool WaitUntilIdle(std::chrono::steady_clock::duration timeout);
  void CancelAll();
  std::size_t active_calls() const;

  const ServiceConfig& config() const { return config_; }
  ServerMetrics& metrics() { return *context_->metrics; }

 private:
  const ServiceConfig config_;
  std::unique_ptr<CacheBackend> no_cache_;      // when config.cache is null
  std::unique_ptr<ServerMetrics> own_metrics_;  // when config.metrics is null
  std::unique_ptr<ServiceContext> context_;
  // SteadyState and PeriodicOrbit (one response type) answer on a per-call arena.
  ArenaMessageAllocator<v1::SteadyStateRequest, v1::SteadyStateResponse> steady_messages_;
  ArenaMessageAllocator<v1::PeriodicOrbitRequest, v1::SteadyStateResponse> orbit_messages_;
};

}  // namespace gearrattle::server
