// Benchmarks of the gRPC service over a real loopback connection (TCP on 127.0.0.1, so
// that HTTP/2 framing and flow control cost what they cost in production), each beside
// a "bare" gRPC service in the same binary that sends the very same messages without
// computing anything: the bare rows are what gRPC itself allows on this machine, and
// service / bare is the overhead of the solver, the conversion and the back-pressure.
//
//   BM_Stream/service   Simulate, 10^6 samples with every channel, one stream per iteration
//   BM_Stream/bare      the same messages replayed by a trivial streaming handler
//   BM_CachedSteadyState/{service,bare}/clients:N
//                       N concurrent clients, each on a connection of its own, sending
//                       SteadyState requests that the cache answers (service) or that a
//                       trivial handler answers with the same response (bare)
//   BM_CachedSweep/service  a 1000-point Sweep whose points the cache answers: what a
//                       repeated parameter study costs once it has been computed
//   BM_Gearbox/service  a three-gear Gearbox request computed from scratch (a service
//                       without a cache): the gears' steady states on the pool, streamed
//
// Client, server and solver share the process and its cores. Medians and the command
// are in docs/performance.md ("Service").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdint>
#include <latch>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include "cache/cache.h"
#include "gearrattle/simulate.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/service.h"

namespace gearrattle::server {
namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------
// Servers

// A gRPC server on an ephemeral loopback port with one service registered.
class LoopbackServer {
 public:
  explicit LoopbackServer(grpc::Service* service) {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service);
    server_ = builder.BuildAndStart();
    if (server_ == nullptr || port == 0) throw std::runtime_error("cannot listen on 127.0.0.1");
    address_ = "127.0.0.1:" + std::to_string(port);
  }
  ~LoopbackServer() { server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2)); }

  // A stub on a TCP connection of its own: channels with equal arguments would
  // otherwise share one subchannel (one connection) through gRPC's global pool.
  std::unique_ptr<v1::GearRattle::Stub> NewStub() const {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return v1::GearRattle::NewStub(
        grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args));
  }

 private:
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
};

// The real service: two solver threads (the machine's cores) and the in-memory cache.
class RealService {
 public:
  // cached: the in-memory cache; otherwise none, so that every request is computed.
  explicit RealService(bool cached = true)
      : cache_(cached ? MakeCacheBackend("memory", 1024) : nullptr) {
    ServiceConfig config;
    config.workers = 2;
    config.cache_salt = "bench";
    config.cache = cache_.get();
    service_ = std::make_unique<GearRattleService>(config);
    server_ = std::make_unique<LoopbackServer>(service_.get());
  }
  ~RealService() {
    service_->CancelAll();
    server_.reset();  // the gRPC server goes before the service (which joins its pool)
  }
  const LoopbackServer& server() const { return *server_; }

 private:
  std::unique_ptr<CacheBackend> cache_;
  std::unique_ptr<GearRattleService> service_;
  std::unique_ptr<LoopbackServer> server_;
};

// Writes `messages` one after the other, each from the previous one's OnWriteDone: the
// fastest a callback-API stream goes, with nothing computed.
class ReplayReactor final : public grpc::ServerWriteReactor<v1::SimulateResponse> {
 public:
  explicit ReplayReactor(const std::vector<v1::SimulateResponse>* messages)
      : messages_(messages) {
    WriteNext();
  }
  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "the stream broke"));
      return;
    }
    WriteNext();
  }
  void OnDone() override { delete this; }

 private:
  void WriteNext() {
    if (next_ == messages_->size()) {
      Finish(grpc::Status::OK);
    } else {
      StartWrite(&(*messages_)[next_++]);
    }
  }

  const std::vector<v1::SimulateResponse>* const messages_;
  std::size_t next_ = 0;
};

// The trivial service: answers Simulate with recorded messages and SteadyState with a
// recorded response, on the gRPC thread.
class BareService final : public v1::GearRattle::CallbackService {
 public:
  BareService(std::vector<v1::SimulateResponse> stream, v1::SteadyStateResponse steady)
      : stream_(std::move(stream)), steady_(std::move(steady)) {}

  grpc::ServerWriteReactor<v1::SimulateResponse>* Simulate(
      grpc::CallbackServerContext* /*context*/, const v1::SimulateRequest* /*request*/) override {
    return new ReplayReactor(&stream_);
  }
  grpc::ServerUnaryReactor* SteadyState(grpc::CallbackServerContext* context,
                                        const v1::SteadyStateRequest* /*request*/,
                                        v1::SteadyStateResponse* response) override {
    *response = steady_;
    grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
    reactor->Finish(grpc::Status::OK);
    return reactor;
  }

 private:
  const std::vector<v1::SimulateResponse> stream_;
  const v1::SteadyStateResponse steady_;
};

// ---------------------------------------------------------------------------------
// Requests and client loops

// 10^6 + 1 samples of every channel (t_s, x, v, a, both forces, region) and the contact
// events: 20 forcing periods of the default model sampled every microsecond.
v1::SimulateRequest MillionSampleRequest() {
  v1::SimulateRequest request;
  request.set_t_end_s(1.0);
  request.set_sample_dt_s(1e-6);
  return request;
}

// The default model (alpha 0.5, GSND): a converged period-1 orbit, so it is cached.
v1::SteadyStateRequest DefaultSteadyRequest() { return v1::SteadyStateRequest{}; }

struct StreamTotals {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;    // serialized message sizes (what gRPC frames)
  std::uint64_t samples = 0;
};

// Reads a whole Simulate stream into one reused message; `keep` (optional) receives a
// copy of every message.
StreamTotals ReadStream(v1::GearRattle::Stub& stub, const v1::SimulateRequest& request,
                        std::vector<v1::SimulateResponse>* keep = nullptr) {
  grpc::ClientContext context;
  auto reader = stub.Simulate(&context, request);
  StreamTotals totals;
  v1::SimulateResponse message;
  while (reader->Read(&message)) {
    ++totals.messages;
    totals.bytes += message.ByteSizeLong();
    if (message.has_chunk()) totals.samples += message.chunk().samples().t_s_size();
    if (keep != nullptr) keep->push_back(message);
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw std::runtime_error("Simulate failed: " + status.error_message());
  return totals;
}

// ---------------------------------------------------------------------------------
// Fixtures: built on first use, torn down by main after the run.

struct Fixtures {
  Fixtures() {
    // What the bare service sends is recorded from the real one, so both put the same
    // messages (the same bytes) on the wire.
    auto stub = real.server().NewStub();
    recorded_totals = ReadStream(*stub, MillionSampleRequest(), &recorded_stream);
    grpc::ClientContext context;
    const grpc::Status status =
        stub->SteadyState(&context, DefaultSteadyRequest(), &recorded_steady);
    if (!status.ok()) throw std::runtime_error("SteadyState failed: " + status.error_message());
    // Replayed as a cache hit, which is what the service answers from now on.
    recorded_steady.set_cache_hit(true);
    bare_service = std::make_unique<BareService>(recorded_stream, recorded_steady);
    bare = std::make_unique<LoopbackServer>(bare_service.get());
  }

  RealService real;
  std::vector<v1::SimulateResponse> recorded_stream;
  StreamTotals recorded_totals;  // of recorded_stream, as the client read it
  v1::SteadyStateResponse recorded_steady;
  std::unique_ptr<BareService> bare_service;
  std::unique_ptr<LoopbackServer> bare;  // declared last: shut down first
};

std::unique_ptr<Fixtures> fixtures;

Fixtures& GetFixtures() {
  if (!fixtures) fixtures = std::make_unique<Fixtures>();
  return *fixtures;
}

const LoopbackServer& ServerFor(bool bare) {
  Fixtures& f = GetFixtures();
  return bare ? *f.bare : f.real.server();
}

// ---------------------------------------------------------------------------------
// Benchmarks

// CPU time of every thread of the process (client, gRPC, solver), in seconds.
double ProcessCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

void Stream(benchmark::State& state, bool bare) {
  auto stub = ServerFor(bare).NewStub();
  const v1::SimulateRequest request = MillionSampleRequest();
  StreamTotals per_stream;
  // Both rows must carry what the recording carried, message for message: then the
  // ratio of their wall times is the stream efficiency and nothing else.
  const StreamTotals& recorded = GetFixtures().recorded_totals;
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    try {
      per_stream = ReadStream(*stub, request);
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
    if (per_stream.bytes != recorded.bytes || per_stream.messages != recorded.messages ||
        per_stream.samples != recorded.samples) {
      state.SkipWithError("the stream differs from the recorded one");
      return;
    }
  }
  const auto streams = static_cast<std::int64_t>(state.iterations());
  // Against the wall time: 2 x wall would mean both cores busy all along.
  state.counters["process_cpu_ms"] =
      1e3 * (ProcessCpuSeconds() - cpu_start) / static_cast<double>(streams);
  state.SetBytesProcessed(streams * static_cast<std::int64_t>(per_stream.bytes));
  state.SetItemsProcessed(streams * static_cast<std::int64_t>(per_stream.samples));
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(per_stream.samples), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB_per_stream"] = static_cast<double>(per_stream.bytes) / 1e6;
  state.counters["messages"] = static_cast<double>(per_stream.messages);
  state.counters["samples"] = static_cast<double>(per_stream.samples);
}

// The server-side work of BM_Stream/service that BM_Stream/bare does not do, on the
// calling thread without gRPC: the solver alone (its samples dropped), then the solver
// with the chunk messages built as the service builds them (serializing them is gRPC's
// work, done in both rows of BM_Stream).
class ChunkingSink final : public core::TrajectorySink {
 public:
  explicit ChunkingSink(bool build_chunks) : build_chunks_(build_chunks) {}
  void OnSamples(const core::SampleBlock& block) override {
    samples += block.size();
    if (!build_chunks_) return;
    v1::SimulateResponse message;
    AppendSamples(block, 0, block.size(), ChannelSelection{},
                  message.mutable_chunk()->mutable_samples());
    chunked += message.chunk().samples().t_s_size();
  }
  void OnContactEvent(const core::ContactEvent& /*event*/) override {}

  std::uint64_t samples = 0;
  std::uint64_t chunked = 0;  // samples that went into chunks

 private:
  const bool build_chunks_;
};

void StreamParts(benchmark::State& state, bool build_chunks) {
  const v1::SimulateRequest request = MillionSampleRequest();
  const ResolvedInputs resolved = ResolveModelSpec(request.model());
  const core::SimulationOptions options =
      ToSimulationOptions(request, resolved.inputs, ServiceLimits{}.default_chunk_samples);
  std::uint64_t samples = 0;
  for (auto _ : state) {
    ChunkingSink sink(build_chunks);
    core::Simulate(resolved.resolved.model, options, &sink);
    samples = sink.samples;
    benchmark::DoNotOptimize(sink.chunked);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * samples));
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kIsIterationInvariantRate);
}

// Requests per client and iteration: enough that starting the clients is negligible.
constexpr int kRequestsPerClient = 64;

double Percentile(std::vector<double>& sorted, double p) {
  const auto index = static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(index, sorted.size() - 1)];
}

void CachedSteadyState(benchmark::State& state, bool bare) {
  const auto clients = static_cast<int>(state.range(0));
  const LoopbackServer& server = ServerFor(bare);
  std::vector<std::unique_ptr<v1::GearRattle::Stub>> stubs;
  for (int i = 0; i < clients; ++i) stubs.push_back(server.NewStub());
  const v1::SteadyStateRequest request = DefaultSteadyRequest();
  {
    // Connect every client (and fill the cache) before anything is timed.
    for (auto& stub : stubs) {
      grpc::ClientContext context;
      v1::SteadyStateResponse response;
      if (!stub->SteadyState(&context, request, &response).ok()) {
        state.SkipWithError("warm-up SteadyState failed");
        return;
      }
    }
  }

  std::vector<std::vector<double>> latencies_us(clients);
  bool all_hits = true;
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    std::latch ready(clients + 1);
    std::vector<char> hits(clients, 1);
    std::vector<std::thread> threads;
    for (int c = 0; c < clients; ++c) {
      threads.emplace_back([&, c] {
        ready.arrive_and_wait();
        v1::SteadyStateResponse response;
        for (int i = 0; i < kRequestsPerClient; ++i) {
          grpc::ClientContext context;
          const Clock::time_point start = Clock::now();
          const grpc::Status status = stubs[c]->SteadyState(&context, request, &response);
          const Clock::time_point end = Clock::now();
          latencies_us[c].push_back(std::chrono::duration<double, std::micro>(end - start).count());
          if (!status.ok() || !response.cache_hit()) hits[c] = 0;
        }
      });
    }
    ready.arrive_and_wait();
    const Clock::time_point start = Clock::now();
    for (std::thread& thread : threads) thread.join();
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - start).count());
    all_hits = all_hits && std::all_of(hits.begin(), hits.end(), [](char h) { return h != 0; });
  }
  if (!all_hits) {
    state.SkipWithError("a request failed or was not a cache hit");
    return;
  }
  const double cpu_seconds = ProcessCpuSeconds() - cpu_start;
  std::vector<double> all;
  for (const auto& one : latencies_us) all.insert(all.end(), one.begin(), one.end());
  // Client and server together: 2 cores allow 2e6 / process_cpu_us requests a second.
  state.counters["process_cpu_us"] = 1e6 * cpu_seconds / static_cast<double>(all.size());
  std::sort(all.begin(), all.end());
  state.SetItemsProcessed(static_cast<std::int64_t>(all.size()));
  state.counters["p50_us"] = Percentile(all, 0.50);
  state.counters["p90_us"] = Percentile(all, 0.90);
  state.counters["p99_us"] = Percentile(all, 0.99);
  state.counters["response_bytes"] = static_cast<double>(GetFixtures().recorded_steady.ByteSizeLong());
}

// A 1000-point load-ratio sweep of the default model; every point converges, so the
// first pass (the warm-up) stores them all and the timed passes are all cache hits.
v1::SweepRequest CachedSweepRequest() {
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < 1000; ++i) request.mutable_inner()->add_values(0.3 + 0.9 * i / 999.0);
  return request;
}

// Reads one Sweep stream; the number of points, or -1 when a point was not a cache hit.
std::int64_t ReadSweep(v1::GearRattle::Stub& stub, const v1::SweepRequest& request,
                       bool require_hits) {
  grpc::ClientContext context;
  auto reader = stub.Sweep(&context, request);
  v1::SweepPoint point;
  std::int64_t points = 0;
  bool all_hits = true;
  while (reader->Read(&point)) {
    ++points;
    all_hits = all_hits && point.cache_hit();
  }
  if (!reader->Finish().ok()) throw std::runtime_error("Sweep failed");
  return (require_hits && !all_hits) ? -1 : points;
}

void CachedSweep(benchmark::State& state) {
  auto stub = ServerFor(/*bare=*/false).NewStub();
  const v1::SweepRequest request = CachedSweepRequest();
  std::int64_t points = 0;
  try {
    ReadSweep(*stub, request, /*require_hits=*/false);  // fills the cache
    for (auto _ : state) {
      points = ReadSweep(*stub, request, /*require_hits=*/true);
      if (points < 0) {
        state.SkipWithError("a point was not a cache hit");
        return;
      }
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.SetItemsProcessed(state.iterations() * points);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

// A gearbox of three loose gears on one excited shaft (one order-1 harmonic of the
// pinion's angular acceleration each; drag torques of 0.05 to 0.2 N m, so that the
// last gear is held against its flank and the others rattle).
v1::GearboxRequest ThreeGearRequest() {
  struct Gear {
    const char* name;
    double acceleration_rad_s2;
    double drag_nm;
    int teeth;
  };
  v1::GearboxRequest request;
  for (const Gear& g : {Gear{"1st", 800.0, 0.05, 46}, Gear{"2nd", 1200.0, 0.08, 40},
                        Gear{"held", 50.0, 0.2, 46}}) {
    v1::GearboxGear* gear = request.add_gears();
    gear->set_name(g.name);
    v1::ModelSpec* model = gear->mutable_model();
    model->mutable_gear_pair()->set_gear_teeth(g.teeth);
    model->mutable_gear_pair()->set_damping_ratio(0.2);
    v1::LooseGear* loose = model->mutable_loading()->mutable_loose_gear();
    loose->set_drag_torque_nm(g.drag_nm);
    v1::Harmonic* first_order = loose->add_acceleration_harmonics();
    first_order->set_order(1);
    first_order->set_amplitude(g.acceleration_rad_s2);
  }
  return request;
}

void Gearbox(benchmark::State& state) {
  static RealService uncached(/*cached=*/false);
  auto stub = uncached.server().NewStub();
  const v1::GearboxRequest request = ThreeGearRequest();
  std::int64_t gears = 0;
  for (auto _ : state) {
    grpc::ClientContext context;
    auto reader = stub->Gearbox(&context, request);
    v1::GearboxResponse message;
    gears = 0;
    bool totals = false;
    while (reader->Read(&message)) {
      if (message.has_gear()) {
        ++gears;
        if (message.gear().cache_hit()) state.SkipWithError("a gear came from a cache");
      }
      totals = totals || message.has_total();
    }
    if (!reader->Finish().ok() || gears != request.gears_size() || !totals) {
      state.SkipWithError("Gearbox failed or came back incomplete");
      return;
    }
  }
  state.counters["gears"] = static_cast<double>(gears);
}

void RegisterAll() {
  for (const bool bare : {false, true}) {
    const std::string variant = bare ? "bare" : "service";
    benchmark::RegisterBenchmark(("BM_Stream/" + variant).c_str(), Stream, bare)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark("BM_StreamParts/solver", StreamParts, false)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_StreamParts/solver+chunks", StreamParts, true)
      ->Unit(benchmark::kMillisecond);
  for (const bool bare : {false, true}) {
    const std::string variant = bare ? "bare" : "service";
    benchmark::RegisterBenchmark(("BM_CachedSteadyState/" + variant).c_str(), CachedSteadyState,
                                 bare)
        ->ArgName("clients")
        ->Arg(1)
        ->Arg(16)
        ->Unit(benchmark::kMillisecond)
        ->UseManualTime();
  }
  benchmark::RegisterBenchmark("BM_CachedSweep/service", CachedSweep)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_Gearbox/service", Gearbox)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace
}  // namespace gearrattle::server

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // One log line per request, as the server writes at its default level "info", would
  // time the terminal; gearrattle-server --log-level warn does the same.
  spdlog::set_level(spdlog::level::warn);
  gearrattle::server::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  gearrattle::server::fixtures.reset();  // servers down before static destruction
  return 0;
}
