// Spectrum: the steady state of the request's model and its spectrum (core's
// ComputeSpectrum), on the pool; not cached (the steady state inside is recomputed, the
// spectrum's sampling being its own).
#include <string>

#include "gearrattle/spectrum.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_unary_call.h"

namespace gearrattle::server {
namespace {

class SpectrumCall final : public PooledUnaryCall {
 public:
  SpectrumCall(ServiceContext* service, const v1::SpectrumRequest& request,
               v1::SpectrumResponse* response)
      : PooledUnaryCall(service, "Spectrum"), response_(response) {
    Start([&] {
      resolved_ = ResolveModelSpec(request.model());
      options_.steady = ToSteadyStateOptions(request.options(), resolved_.inputs);
      const v1::SpectrumOptions& s = request.spectrum();
      if (s.has_max_order()) options_.max_order = s.max_order();
      if (s.has_samples_per_period()) options_.samples_per_period = s.samples_per_period();
      if (s.has_periods()) options_.periods = s.periods();
      if (s.has_segment_periods()) options_.segment_periods = s.segment_periods();
      core::ViolationCollector violations;
      options_.CheckInto(&violations);
      violations.ThrowIfAny();
      CheckSteadyLimits(options_.steady, this->service()->limits);
      // The orbit the order spectrum transforms is sampled more densely than a steady
      // state's: bounded as a simulation's samples.
      CheckSpectrumLimits(options_, core::OrderSamplesPerPeriod(resolved_.resolved.model, options_),
                          this->service()->limits);
    });
  }

 private:
  grpc::Status Compute() override {
    const core::SpectrumResult r =
        core::ComputeSpectrum(resolved_.resolved.model, options_, cancel_token());
    if (r.outcome == core::SteadyOutcome::kCancelled) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the spectrum was cancelled");
    }
    ToProto(resolved_, response_->mutable_model());
    response_->set_outcome(ToProto(r.outcome));
    response_->set_message(r.message);
    response_->set_multiplicity(r.multiplicity);
    response_->set_basis(r.lines.empty()                               ? v1::SPECTRUM_BASIS_UNSPECIFIED
                         : r.basis == core::SpectrumBasis::kOrders ? v1::SPECTRUM_BASIS_ORDERS
                                                                   : v1::SPECTRUM_BASIS_WELCH);
    response_->set_window(r.window);
    response_->set_resolution_hz(r.resolution_hz);
    response_->set_segments(r.segments);
    for (const core::SpectrumLine& line : r.lines) {
      v1::SpectrumLine* out = response_->add_lines();
      out->set_frequency_hz(line.frequency_hz);
      out->set_order(line.order);
      out->set_acceleration_m_s2(line.acceleration_m_s2);
      out->set_mesh_force_n(line.mesh_force_n);
    }
    response_->set_wall_time_s(r.wall_time_s);
    log().set_detail(std::string("spectrum basis=") + v1::SpectrumBasis_Name(response_->basis()));
    return grpc::Status::OK;
  }

  v1::SpectrumResponse* const response_;  // owned by gRPC, alive until OnDone
  ResolvedInputs resolved_;
  core::SpectrumOptions options_;
};

}  // namespace

grpc::ServerUnaryReactor* StartSpectrumCall(ServiceContext* service,
                                           const v1::SpectrumRequest& request,
                                           v1::SpectrumResponse* response) {
  return new SpectrumCall(service, request, response);
}

}  // namespace gearrattle::server
