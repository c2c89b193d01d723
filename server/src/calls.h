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

grpc::ServerWriteReactor<v1::SweepPoint>* StartSweepCall(ServiceContext* service,
                                                         const v1::SweepRequest& request);

}  // namespace gearrattle::server
