#include "rpc_errors.h"

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace gearrattle::cli {

std::string DescribeRpcStatus(const grpc::Status& status) {
  std::string text = StatusCodeName(status.error_code()) + ": " + status.error_message();
  if (status.error_details().empty()) return text;

  google::rpc::Status rich;
  if (!rich.ParseFromString(status.error_details())) {
    return text + "\n  (status details present but not a google.rpc.Status)";
  }
  for (const google::protobuf::Any& detail : rich.details()) {
    google::rpc::BadRequest bad_request;
    if (detail.Is<google::rpc::BadRequest>() && detail.UnpackTo(&bad_request)) {
      for (const auto& violation : bad_request.field_violations()) {
        text += "\n  " + violation.field() + ": " + violation.description();
      }
    } else {
      text += "\n  (detail of type " + detail.type_url() + ")";
    }
  }
  return text;
}

}  // namespace gearrattle::cli
