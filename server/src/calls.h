// The reactors behind each RPC, one file each. Each function returns a reactor that
// owns itself (deleted in OnDone) and has already finished the call when the request
// was refused (draining, invalid, over a limit, no capacity).
#pragma once

#include <grpcpp/grpcpp.h>

#include "gearrattle/v1/gearrattle.pb.h"
#include "src/service_context.h"

namespace gearrattle::server {

grpc::ServerWriteReactor<v1::SimulateResponse>* StartSimulateCall(
    ServiceContext* service, const v1::SimulateRequest& request);

grpc::ServerUnaryReactor* StartSteadyStateCall(ServiceContext* service,
                                               const v1::SteadyStateRequest& request,
                                               v1::SteadyStateResponse* response);

// The SteadyState of a request whose `of` is a system (system_steady_state_call.cc).
grpc::ServerUnaryReactor* StartSystemSteadyStateCall(ServiceContext* service,
                                                     const v1::SteadyStateRequest& request,
                                                     v1::SteadyStateResponse* response);

// The SteadyState of a request whose `of` is a driveline (system_steady_state_call.cc).
grpc::ServerUnaryReactor* StartDrivelineSteadyStateCall(ServiceContext* service,
                                                        const v1::SteadyStateRequest& request,
                                                        v1::SteadyStateResponse* response);

// The PeriodicOrbit of a request whose `of` is a system (system_steady_state_call.cc).
grpc::ServerUnaryReactor* StartSystemPeriodicOrbitCall(ServiceContext* service,
                                                       const v1::PeriodicOrbitRequest& request,
                                                       v1::SteadyStateResponse* response);

// The Sweep of a request whose `of` is a driveline (system_sweep_call.cc).
grpc::ServerWriteReactor<v1::SweepPoint>* StartDrivelineSweepCall(ServiceContext* service,
                                                                  const v1::SweepRequest& request);
grpc::ServerWriteReactor<v1::SweepPoint>* StartSystemSweepCall(ServiceContext* service,
                                                               const v1::SweepRequest& request);

grpc::ServerWriteReactor<v1::SweepPoint>* StartSweepCall(ServiceContext* service,
                                                         const v1::SweepRequest& request);

grpc::ServerUnaryReactor* StartPeriodicOrbitCall(ServiceContext* service,
                                                 const v1::PeriodicOrbitRequest& request,
                                                 v1::SteadyStateResponse* response);

grpc::ServerWriteReactor<v1::ContinueResponse>* StartContinueCall(
    ServiceContext* service, const v1::ContinueRequest& request);

// The Continue of a request whose `of` is a system (system_continue_call.cc).
grpc::ServerWriteReactor<v1::ContinueResponse>* StartSystemContinueCall(
    ServiceContext* service, const v1::ContinueRequest& request);

grpc::ServerUnaryReactor* StartLyapunovCall(ServiceContext* service,
                                            const v1::LyapunovRequest& request,
                                            v1::LyapunovResponse* response);

// The Lyapunov of a request whose `of` is a system (system_lyapunov_call.cc).
grpc::ServerUnaryReactor* StartSystemLyapunovCall(ServiceContext* service,
                                                  const v1::LyapunovRequest& request,
                                                  v1::LyapunovResponse* response);

grpc::ServerUnaryReactor* StartSpectrumCall(ServiceContext* service,
                                           const v1::SpectrumRequest& request,
                                           v1::SpectrumResponse* response);
grpc::ServerWriteReactor<v1::DiagramPoint>* StartBifurcationCall(
    ServiceContext* service, const v1::BifurcationRequest& request);
// A system's diagram (the request's `system`), dispatched to by StartBifurcationCall.
grpc::ServerWriteReactor<v1::DiagramPoint>* StartSystemBifurcationCall(
    ServiceContext* service, const v1::BifurcationRequest& request);

grpc::ServerWriteReactor<v1::GearboxResponse>* StartGearboxCall(
    ServiceContext* service, const v1::GearboxRequest& request);

}  // namespace gearrattle::server
