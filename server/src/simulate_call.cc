// Simulate: header, chunks while the solver runs, summary; of a gear pair or, for a
// request's `system`, of a coupled system.
//
// The solver runs on a pool thread and delivers blocks to a sink, which cuts them into
// SimulateChunk messages of chunk_samples samples (ChunkStream) and hands each to the
// stream writer. Write() blocks while two messages are queued, so the solver advances at
// the client's pace and memory stays at a couple of chunks whatever the run's length.
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/simulate.h"
#include "gearrattle/system_simulate.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/metrics.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {
namespace {

// One message being written and one ready: enough to keep the stream busy.
constexpr std::size_t kQueuedMessages = 2;

// The chunk being filled and when it goes out. Runs on the solver thread.
class ChunkStream {
 public:
  using Emit = std::function<bool(v1::SimulateResponse)>;

  ChunkStream(std::size_t chunk_samples, Emit emit, ServerMetrics* metrics)
      : chunk_samples_(chunk_samples), emit_(std::move(emit)), metrics_(metrics) {}

  // Samples [0, count) of a block, in pieces that fill chunks: append(begin, end, chunk)
  // copies samples [begin, end) into the chunk.
  template <typename Append>
  void AddSamples(std::size_t count, Append append) {
    std::size_t begin = 0;
    while (!stopped_ && begin < count) {
      const std::size_t take = std::min(chunk_samples_ - pending_samples_, count - begin);
      append(begin, begin + take, &pending_);
      pending_samples_ += take;
      begin += take;
      if (pending_samples_ == chunk_samples_) Flush();
    }
  }

  // The chunk an event is added to (null once the call has stopped), then EventAdded.
  v1::SimulateChunk* chunk_for_event() { return stopped_ ? nullptr : &pending_; }
  // A run without samples (sample_dt_s = 0) still streams its events in bounded chunks.
  void EventAdded(int events_in_chunk) {
    if (static_cast<std::size_t>(events_in_chunk) >= chunk_samples_) Flush();
  }

  // Sends what is pending. Once a send fails (the call is cancelled) everything after it
  // is dropped at once, so the solver only pays for polling its token.
  void Flush() {
    if (stopped_ || (pending_samples_ == 0 && pending_.events_size() == 0 &&
                     pending_.system_events_size() == 0)) {
      return;
    }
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
  const std::size_t chunk_samples_;
  const Emit emit_;
  ServerMetrics* const metrics_;
  v1::SimulateChunk pending_;
  std::size_t pending_samples_ = 0;
  std::uint64_t next_index_ = 0;
  bool stopped_ = false;
};

class ChunkSink final : public core::TrajectorySink {
 public:
  ChunkSink(const ChannelSelection& channels, ChunkStream* stream)
      : channels_(channels), stream_(stream) {}

  void OnSamples(const core::SampleBlock& block) override {
    stream_->AddSamples(block.size(), [&](std::size_t begin, std::size_t end,
                                          v1::SimulateChunk* chunk) {
      AppendSamples(block, begin, end, channels_, chunk->mutable_samples());
    });
  }

  void OnContactEvent(const core::ContactEvent& event) override {
    v1::SimulateChunk* chunk = stream_->chunk_for_event();
    if (chunk == nullptr) return;
    ToProto(event, chunk->add_events());
    stream_->EventAdded(chunk->events_size());
  }

 private:
  const ChannelSelection channels_;
  ChunkStream* const stream_;
};

class SystemChunkSink final : public core::SystemTrajectorySink {
 public:
  SystemChunkSink(const ChannelSelection& channels, ChunkStream* stream)
      : channels_(channels), stream_(stream) {}

  void OnSamples(const core::SystemSampleBlock& block) override {
    stream_->AddSamples(block.size(), [&](std::size_t begin, std::size_t end,
                                          v1::SimulateChunk* chunk) {
      AppendSystemSamples(block, begin, end, channels_, chunk->mutable_system_samples());
    });
  }

  void OnClearanceEvent(const core::ClearanceEvent& event) override {
    v1::SimulateChunk* chunk = stream_->chunk_for_event();
    if (chunk == nullptr) return;
    ToProto(event, chunk->add_system_events());
    stream_->EventAdded(chunk->system_events_size());
  }

 private:
  const ChannelSelection channels_;
  ChunkStream* const stream_;
};

// What both calls do on the pool thread: the header, the run through a sink of chunks,
// the summary.
class StreamedRunCall : public PooledStreamCall<v1::SimulateResponse> {
 protected:
  explicit StreamedRunCall(ServiceContext* service)
      : PooledStreamCall(service, "Simulate", kQueuedMessages) {}

  // run(stream) simulates into a sink over `stream` and returns the summary as a
  // message and the samples written.
  template <typename Run>
  grpc::Status Stream(v1::SimulateResponse header, std::size_t chunk_samples, Run run) {
    if (!Write(std::move(header))) return Cancelled();
    ChunkStream stream(
        chunk_samples, [this](v1::SimulateResponse chunk) { return Write(std::move(chunk)); },
        service()->metrics);
    v1::SimulateResponse last;
    const std::int64_t samples = run(&stream, last.mutable_summary());
    stream.Flush();
    if (cancelled() || last.summary().outcome() == v1::RUN_OUTCOME_CANCELLED) return Cancelled();
    log().set_detail("samples=" + std::to_string(samples));
    if (!Write(std::move(last))) return Cancelled();
    return grpc::Status::OK;
  }

  static grpc::Status Cancelled() {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the simulation was cancelled");
  }

  v1::SimulateResponse Header(std::string key, std::uint64_t expected_samples) {
    log().set_cache_key(key);
    v1::SimulateResponse header;
    header.mutable_header()->set_cache_key(std::move(key));
    header.mutable_header()->set_expected_samples(expected_samples);
    return header;
  }
};

class SimulateCall final : public StreamedRunCall {
 public:
  SimulateCall(ServiceContext* service, const v1::SimulateRequest& request)
      : StreamedRunCall(service) {
    Start([&] { Prepare(request); });
  }

 private:
  // Conversion, core's validation and the limits: cheap, so done on the gRPC thread.
  void Prepare(const v1::SimulateRequest& request) {
    resolved_ = ResolveModelSpec(request.model());
    options_ = ToSimulationOptions(request, resolved_.inputs, service()->limits.default_chunk_samples);
    channels_ = ToChannelSelection(request.channels());
    core::ValidateSimulation(resolved_.resolved.model, options_);  // core's own rules
    const std::uint64_t expected = core::CountSamples(options_);
    CheckSimulationLimits(resolved_.resolved.model, options_, expected, service()->limits);
    header_ = Header(SimulationCacheKey(resolved_.resolved.model, options_, service()->cache_salt),
                     expected);
    ToProto(resolved_, header_.mutable_header()->mutable_model());
  }

  // On a pool thread.
  grpc::Status Compute() override {
    return Stream(std::move(header_), options_.block_size,
                  [this](ChunkStream* stream, v1::SimulateSummary* out) {
                    ChunkSink sink(channels_, stream);
                    const core::SimulationSummary summary =
                        core::Simulate(resolved_.resolved.model, options_, &sink, &cancel_token());
                    ToProto(summary, out);
                    return summary.samples_written;
                  });
  }

  ResolvedInputs resolved_;
  core::SimulationOptions options_;
  ChannelSelection channels_;
  v1::SimulateResponse header_;
};

class SystemSimulateCall final : public StreamedRunCall {
 public:
  SystemSimulateCall(ServiceContext* service, const v1::SimulateRequest& request)
      : StreamedRunCall(service) {
    Start([&] { Prepare(request); });
  }

 private:
  void Prepare(const v1::SimulateRequest& request) {
    system_ = FromProto(request.system());
    core::ValidateSystem(system_, service()->limits.system);
    options_ = ToSystemSimulationOptions(request, service()->limits.default_chunk_samples);
    channels_ = ToChannelSelection(request.channels());
    core::ValidateSystemSimulation(system_, options_);
    const std::uint64_t expected = core::CountSystemSamples(options_);
    CheckSystemSimulationLimits(system_, options_, expected, service()->limits);
    header_ = Header(SystemSimulationCacheKey(system_, options_, service()->cache_salt), expected);
    v1::SimulateHeader* h = header_.mutable_header();
    h->mutable_system_coordinates()->Add(system_.coordinates.begin(), system_.coordinates.end());
    for (const core::ClearanceSpec& c : system_.clearances) h->add_system_clearances(c.name);
  }

  grpc::Status Compute() override {
    return Stream(std::move(header_), options_.block_size,
                  [this](ChunkStream* stream, v1::SimulateSummary* out) {
                    SystemChunkSink sink(channels_, stream);
                    const core::SystemSimulationSummary summary =
                        core::SimulateSystem(system_, options_, &sink, &cancel_token());
                    ToProto(summary, out);
                    return summary.samples_written;
                  });
  }

  core::SystemModel system_;
  core::SystemSimulationOptions options_;
  ChannelSelection channels_;
  v1::SimulateResponse header_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SimulateResponse>* StartSimulateCall(
    ServiceContext* service, const v1::SimulateRequest& request) {
  if (request.has_system()) return new SystemSimulateCall(service, request);
  return new SimulateCall(service, request);
}

}  // namespace gearrattle::server
