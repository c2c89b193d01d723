#include "src/service.h"

#include <thread>

#include <grpcpp/grpcpp.h>

#include "gearrattle/version.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/request_log.h"
#include "src/status.h"

namespace gearrattle::server {
namespace {

#ifndef GEARRATTLE_VERSION
#define GEARRATTLE_VERSION "unknown"
#endif
#ifndef GEARRATTLE_BUILD_INFO
#define GEARRATTLE_BUILD_INFO "unknown"
#endif

int EffectiveWorkers(int workers) {
  if (workers > 0) return workers;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware > 0 ? static_cast<int>(hardware) : 1;
}

void FillLimits(const ServiceLimits& limits, v1::Limits* out) {
  out->set_max_samples_per_simulation(limits.max_samples_per_simulation);
  out->set_max_simulated_time_s(limits.max_simulated_time_s);
  out->set_max_sweep_points(limits.max_sweep_points);
  out->set_max_periods(limits.max_periods);
  out->set_max_samples_per_period(limits.max_samples_per_period);
  out->set_max_chunk_samples(limits.max_chunk_samples);
  out->set_default_chunk_samples(limits.default_chunk_samples);
  out->set_max_simulated_periods(limits.max_simulated_periods);
  out->set_max_orbit_samples(limits.max_orbit_samples);
  out->set_max_branch_points(limits.max_branch_points);
  out->set_max_lyapunov_periods(limits.max_lyapunov_periods);
  out->set_max_diagram_periods(limits.max_diagram_periods);
  out->set_max_diagram_values(limits.max_diagram_values);
  out->set_max_strobe_points(limits.max_strobe_points);
  out->set_max_gearbox_gears(limits.max_gearbox_gears);
  out->set_max_system_coordinates(limits.system.max_coordinates);
  out->set_max_system_clearances(limits.system.max_clearances);
  out->set_max_system_harmonics(limits.system.max_harmonics);
}

}  // namespace

GearRattleService::GearRattleService(const ServiceConfig& config) : config_(config) {
  CacheBackend* backend = config.cache;
  if (backend == nullptr) {
    no_cache_ = MakeCacheBackend("none", 0);
    backend = no_cache_.get();
  }
  ServerMetrics* metrics = config.metrics;
  if (metrics == nullptr) {
    own_metrics_ = std::make_unique<ServerMetrics>();
    metrics = own_metrics_.get();
  }
  context_ = std::make_unique<ServiceContext>(
      config.limits, config.cache_salt, backend, metrics, EffectiveWorkers(config.workers),
      config.queue_capacity, config.max_sweep_threads);
  SetMessageAllocatorFor_SteadyState(&steady_messages_);
  SetMessageAllocatorFor_PeriodicOrbit(&orbit_messages_);
}

GearRattleService::~GearRattleService() = default;

grpc::ServerWriteReactor<v1::SimulateResponse>* GearRattleService::Simulate(
    grpc::CallbackServerContext* /*context*/, const v1::SimulateRequest* request) {
  return StartSimulateCall(context_.get(), *request);
}

grpc::ServerUnaryReactor* GearRattleService::SteadyState(grpc::CallbackServerContext* /*context*/,
                                                         const v1::SteadyStateRequest* request,
                                                         v1::SteadyStateResponse* response) {
  return StartSteadyStateCall(context_.get(), *request, response);
}

grpc::ServerWriteReactor<v1::SweepPoint>* GearRattleService::Sweep(
    grpc::CallbackServerContext* /*context*/, const v1::SweepRequest* request) {
  return StartSweepCall(context_.get(), *request);
}

grpc::ServerUnaryReactor* GearRattleService::PeriodicOrbit(
    grpc::CallbackServerContext* /*context*/, const v1::PeriodicOrbitRequest* request,
    v1::SteadyStateResponse* response) {
  return StartPeriodicOrbitCall(context_.get(), *request, response);
}

grpc::ServerWriteReactor<v1::ContinueResponse>* GearRattleService::Continue(
    grpc::CallbackServerContext* /*context*/, const v1::ContinueRequest* request) {
  return StartContinueCall(context_.get(), *request);
}

grpc::ServerUnaryReactor* GearRattleService::Spectrum(grpc::CallbackServerContext* /*context*/,
                                                      const v1::SpectrumRequest* request,
                                                      v1::SpectrumResponse* response) {
  return StartSpectrumCall(context_.get(), *request, response);
}

grpc::ServerUnaryReactor* GearRattleService::Lyapunov(grpc::CallbackServerContext* /*context*/,
                                                      const v1::LyapunovRequest* request,
                                                      v1::LyapunovResponse* response) {
  return StartLyapunovCall(context_.get(), *request, response);
}

grpc::ServerWriteReactor<v1::DiagramPoint>* GearRattleService::Bifurcation(
    grpc::CallbackServerContext* /*context*/, const v1::BifurcationRequest* request) {
  return StartBifurcationCall(context_.get(), *request);
}

grpc::ServerWriteReactor<v1::GearboxResponse>* GearRattleService::Gearbox(
    grpc::CallbackServerContext* /*context*/, const v1::GearboxRequest* request) {
  return StartGearboxCall(context_.get(), *request);
}

grpc::ServerUnaryReactor* GearRattleService::Describe(grpc::CallbackServerContext* context,
                                                      const v1::DescribeRequest* /*request*/,
                                                      v1::DescribeResponse* response) {
  // Cheap and bounded: answered on the gRPC thread, without the pool.
  RequestLog log("Describe", context_->metrics);
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  if (context_->tracker.draining()) {
    const grpc::Status status = DrainingStatus();
    log.Write(status);
    reactor->Finish(status);
    return reactor;
  }
  response->set_server_version(GEARRATTLE_VERSION);
  response->set_model_version(std::string(core::kModelVersion));
  response->set_solver_version(std::string(core::kSolverVersion));
  response->set_sundials_version(std::string(core::SundialsVersion()));
  response->set_grpc_version(grpc::Version());
  response->set_build(GEARRATTLE_BUILD_INFO);
  FillLimits(config_.limits, response->mutable_limits());
  *response->mutable_defaults() = DefaultModelSpec();
  *response->mutable_loose_gear_defaults() = DefaultLooseGear();
  *response->mutable_steady_defaults() = DefaultSteadyOptions();
  *response->mutable_shooting_defaults() = DefaultShootingOptions();
  *response->mutable_continuation_defaults() = DefaultContinuationOptions();
  *response->mutable_lyapunov_defaults() = DefaultLyapunovOptions();
  *response->mutable_diagram_defaults() = DefaultDiagramOptions();
  for (const std::string& name : SweepParameterNames()) response->add_sweep_parameters(name);
  response->set_cache_backend(context_->backend->Describe());
  response->set_workers(context_->pool.threads());
  response->set_queue_capacity(context_->pool.queue_capacity());
  log.Write(grpc::Status::OK);
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

void GearRattleService::StartDraining() { context_->tracker.StartDraining(); }

bool GearRattleService::WaitUntilIdle(std::chrono::steady_clock::duration timeout) {
  return context_->tracker.WaitUntilIdle(timeout);
}

void GearRattleService::CancelAll() { context_->tracker.CancelAll(); }

std::size_t GearRattleService::active_calls() const { return context_->tracker.active(); }

}  // namespace gearrattle::server
