#include "rpc_errors.h"

#include "field_flags.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace gearrattle::cli {

std::string DescribeRpcStatus(const grpc::Status& status) {
  const std::string code = StatusCodeName(status.error_code()) + ": ";
  google::rpc::Status rich;
  if (status.error_details().empty() || !rich.ParseFromString(status.error_details())) {
    return code + status.error_message();
  }
  // The violations say all the message says, with the flag that set each field.
  std::string violations;
  for (const google::protobuf::Any& detail : rich.details()) {
    google::rpc::BadRequest bad_request;
    if (!detail.Is<google::rpc::BadRequest>() || !detail.UnpackTo(&bad_request)) continue;
    for (const auto& violation : bad_request.field_violations()) {
      if (!violations.empty()) violations += "; ";
      const std::string flag = FlagForField(violation.field());
      violations += flag.empty() ? violation.field() : flag + " (" + violation.field() + ")";
      violations += " " + violation.description();
    }
  }
  return code + (violations.empty() ? status.error_message() : violations);
}

}  // namespace gearrattle::cli
