// Simulate: header, chunks while the solver runs, summary.
//
// The solver runs on a pool thread and delivers blocks to ChunkSink, which cuts them
// into SimulateChunk messages of chunk_samples samples and hands each to the stream
// writer. Write() blocks while two messages are queued, so the solver advances at the
// client's pace and memory stays at a couple of chunks whatever the run's length.
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/simulate.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/metrics.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {
namespace {

// One message being written and one ready: enough to keep the stream busy.
constexpr std::size_t kQueuedMessages = 2;

// Cuts the solver's blocks and events into chunks. Runs on the solver thread.
class ChunkSink final : public core::TrajectorySink {
 public:
  using Emit = std::function<bool(v1::SimulateResponse)>;

  ChunkSink(const ChannelSelection& channels, std::size_t chunk_samples, Emit emit,
            ServerMetrics* metrics)
      : channels_(channels), chunk_samples_(chunk_samples), emit_(std::move(emit)),
        metrics_(metrics) {}

  void OnSamples(const core::SampleBlock& block) override {
    std::size_t begin = 0;
    while (!stopped_ && begin < block.size()) {
      const std::size_t take = std::min(chunk_samples_ - pending_samples_, block.size() - begin);
      AppendSamples(block, begin, begin + take, channels_, pending_.mutable_samples());
      pending_samples_ += take;
      begin += take;
      if (pending_samples_ == chunk_samples_) Flush();
    }
  }

  void OnContactEvent(const core::ContactEvent& event) override {
    if (stopped_) return;
    ToProto(event, pending_.add_events());
    // A run without samples (sample_dt_s = 0) still streams its events in bounded chunks.
    if (static_cast<std::size_t>(pending_.events_size()) >= chunk_samples_) Flush();
  }

  // Sends what is pending. Once a send fails (the call is cancelled) everything after it
  // is dropped at once, so the solver only pays for polling its token.
  void Flush() {
    if (stopped_ || (pending_samples_ == 0 && pending_.events_size() == 0)) return;
    pending_.set_first_sample_index(next_index_);
    next_index_ += pending_samples_;
    const std::size_t samples = pending_samples_;
    v1::SimulateResponse response;
    *response.mutable_chunk() = std::move(pending_);
    pending_.Clear();
    pending_samples_ = 0;
    if (emit_(std::move(response))) {
      metrics_->SamplesStreamed(samples);
    } else {
      stopped_ = true;
    }
  }

 private:
  const ChannelSelection channels_;
  const std::size_t chunk_samples_;
  const Emit emit_;
  ServerMetrics* const metrics_;
  v1::SimulateChunk pending_;
  std::size_t pending_samples_ = 0;
  std::uint64_t next_index_ = 0;
  bool stopped_ = false;
};

class SimulateCall final : public PooledStreamCall<v1::SimulateResponse> {
 public:
  SimulateCall(ServiceContext* service, const v1::SimulateRequest& request)
      : PooledStreamCall(service, "Simulate", kQueuedMessages) {
    Start([&] { Prepare(request); });
  }

 private:
  // Conversion, core's validation and the limits: cheap, so done on the gRPC thread.
  void Prepare(const v1::SimulateRequest& request) {
    resolved_ = ResolveModelSpec(request.model());
    options_ = ToSimulationOptions(request, resolved_.inputs, service()->limits.default_chunk_samples);
    channels_ = ToChannelSelection(request.channels());
    core::ValidateSimulation(resolved_.resolved.model, options_);  // core's own rules
    expected_samples_ = core::CountSamples(options_);
    CheckSimulationLimits(resolved_.resolved.model, options_, expected_samples_, service()->limits);
    cache_key_ = SimulationCacheKey(resolved_.resolved.model, options_, service()->cache_salt);
    log().set_cache_key(cache_key_);
  }

  // On a pool thread.
  grpc::Status Compute() override {
    v1::SimulateResponse header;
    ToProto(resolved_, header.mutable_header()->mutable_model());
    header.mutable_header()->set_cache_key(cache_key_);
    header.mutable_header()->set_expected_samples(expected_samples_);
    if (!Write(std::move(header))) return Cancelled();

    ChunkSink sink(
        channels_, options_.block_size,
        [this](v1::SimulateResponse chunk) { return Write(std::move(chunk)); }, service()->metrics);
    const core::SimulationSummary summary =
        core::Simulate(resolved_.resolved.model, options_, &sink, &cancel_token());
    sink.Flush();
    if (cancelled() || summary.outcome == core::RunOutcome::kCancelled) return Cancelled();
    log().set_detail("samples=" + std::to_string(summary.samples_written));

    v1::SimulateResponse last;
    ToProto(summary, last.mutable_summary());
    if (!Write(std::move(last))) return Cancelled();
    return grpc::Status::OK;
  }

  static grpc::Status Cancelled() {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the simulation was cancelled");
  }

  ResolvedInputs resolved_;
  core::SimulationOptions options_;
  ChannelSelection channels_;
  std::uint64_t expected_samples_ = 0;
  std::string cache_key_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SimulateResponse>* StartSimulateCall(
    ServiceContext* service, const v1::SimulateRequest& request) {
  return new SimulateCall(service, request);
}

}  // namespace gearrattle::server
