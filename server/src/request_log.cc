#include "src/request_log.h"

#include <spdlog/spdlog.h>

#include "src/metrics.h"
#include "support/status_code_name.h"

namespace gearrattle::server {

void RequestLog::Write(const grpc::Status& status) const {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  metrics_->RecordRequest(method_, status.error_code(), seconds);
  const double ms = seconds * 1e3;
  spdlog::info("rpc={} key={} cache={} ms={:.1f} status={}{}{}", method_, cache_key_, cache_, ms,
               rpc::StatusCodeName(status.error_code()), detail_.empty() ? "" : " ", detail_);
}

}  // namespace gearrattle::server
