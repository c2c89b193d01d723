#include "src/status.h"

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace gearrattle::server {

namespace {

// A status whose details carry a google.rpc.BadRequest with one violation per field.
grpc::Status BadRequestStatus(grpc::StatusCode code, const std::string& message,
                              const std::vector<ProtoFieldViolation>& violations) {
  google::rpc::BadRequest bad_request;
  for (const ProtoFieldViolation& v : violations) {
    google::rpc::BadRequest::FieldViolation* out = bad_request.add_field_violations();
    out->set_field(v.field);
    out->set_description(v.description);
  }
  google::rpc::Status status;
  status.set_code(code);
  status.set_message(message);
  status.add_details()->PackFrom(bad_request);
  // The three-argument constructor sends the bytes as "grpc-status-details-bin".
  return grpc::Status(code, message, status.SerializeAsString());
}

}  // namespace

grpc::Status InvalidArgumentStatus(const std::vector<ProtoFieldViolation>& violations) {
  return BadRequestStatus(grpc::StatusCode::INVALID_ARGUMENT, DescribeViolations(violations),
                          violations);
}

grpc::Status ToGrpcStatus(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const core::InvalidInputError& e) {
    return InvalidArgumentStatus(ToProtoViolations(e));
  } catch (const ServiceError& e) {
    switch (e.kind()) {
      case ServiceError::Kind::kLimit:
        if (!e.violation().field.empty()) {
          return BadRequestStatus(grpc::StatusCode::RESOURCE_EXHAUSTED, e.what(),
                                  {e.violation()});
        }
        return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, e.what());
      case ServiceError::Kind::kCapacity:
        return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, e.what());
      case ServiceError::Kind::kDraining:
        return grpc::Status(grpc::StatusCode::UNAVAILABLE, e.what());
    }
    return grpc::Status(grpc::StatusCode::INTERNAL, e.what());
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::INTERNAL, std::string("internal error: ") + e.what());
  } catch (...) {
    return grpc::Status(grpc::StatusCode::INTERNAL, "internal error");
  }
}

grpc::Status DrainingStatus() {
  return ToGrpcStatus(std::make_exception_ptr(
      ServiceError(ServiceError::Kind::kDraining, "the server is shutting down")));
}

grpc::Status PoolFullStatus() {
  return ToGrpcStatus(std::make_exception_ptr(ServiceError(
      ServiceError::Kind::kCapacity, "all solver workers are busy and the queue is full")));
}

}  // namespace gearrattle::server
