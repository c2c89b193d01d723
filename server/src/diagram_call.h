// What the Bifurcation calls of a gear pair and of a system share: one point per value in
// streaming order, each answered from the Lyapunov cache or with its violations, and the
// call's log line and status at the end.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "src/conversion.h"
#include "src/lyapunov_cache.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {

class DiagramCall : public PooledStreamCall<v1::DiagramPoint> {
 protected:
  // A point holds at most max_strobe_points numbers' worth of strobe points (1.6 MB): a
  // few queued.
  static constexpr std::size_t kQueuedMessages = 4;

  explicit DiagramCall(ServiceContext* service)
      : PooledStreamCall(service, "Bifurcation", kQueuedMessages) {}

  // The point of one value (of any diagram's value type), its answer still to come.
  template <typename Value>
  v1::DiagramPoint PointOf(const Value& value) const {
    v1::DiagramPoint point;
    point.set_index(value.index);
    point.set_value_index(value.value_index);
    point.set_direction(ToProto(value.direction));
    point.set_value(value.value);
    point.set_total(total_);
    return point;
  }

  void SendInvalid(v1::DiagramPoint point, const core::InvalidInputError& error) {
    ToProto(error.violations(), point.mutable_invalid());
    Send(std::move(point));
  }

  // The cached answer sent; false when the computation was cancelled (nothing sent).
  bool SendAnswer(v1::DiagramPoint point, std::string key, AttractorLookup lookup) {
    if (lookup.result.outcome() == v1::RUN_OUTCOME_CANCELLED) return false;
    point.set_cache_key(std::move(key));
    point.set_cache_hit(lookup.cache_hit);
    if (lookup.cache_hit) ++cache_hits_;
    *point.mutable_result() = std::move(lookup.result);
    Send(std::move(point));
    return true;
  }

  // After the walk: the log line ("points=" with `detail` before it) and the status.
  grpc::Status Finished(const std::string& detail) {
    log().set_cache(std::to_string(cache_hits_) + "/" + std::to_string(written_));
    log().set_detail(detail + "points=" + std::to_string(written_) + "/" + std::to_string(total_));
    if (cancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "the diagram was cancelled");
    return grpc::Status::OK;
  }

  std::uint64_t total_ = 0;

 private:
  void Send(v1::DiagramPoint point) {
    if (Write(std::move(point))) ++written_;
  }

  std::uint64_t written_ = 0;
  std::uint64_t cache_hits_ = 0;
};

}  // namespace gearrattle::server
