// The one place where proto messages become core structs and back. Everything else in
// the server speaks core types; nothing else includes both a .pb.h and a core header
// for the purpose of copying fields.
//
// Errors: conversion throws core::InvalidInputError for input it rejects itself (an
// unknown enum value, a sweep parameter that does not exist). Field names are the
// request's proto paths everywhere, core's included (core names its violations after
// the API), so a violation is reported as it is: no renaming.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gearrattle/bifurcation.h"
#include "gearrattle/continuation.h"
#include "gearrattle/driveline.h"
#include "gearrattle/input_error.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/model.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_bifurcation.h"
#include "gearrattle/system_lyapunov.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::server {

// What a ModelSpec says, in core terms, before resolution.
struct ModelInputs {
  core::GearPairSpec gear_pair;
  core::LoadingSpec loading;
  core::DampingLaw damping_law = core::DampingLaw::kNonlinear;
  core::State initial_state;
  core::SolverOptions solver;
};

// A ModelSpec that resolved: the inputs and the SI model the solvers use.
struct ResolvedInputs {
  ModelInputs inputs;
  core::ResolvedModel resolved;
};

// ---------------------------------------------------------------------------------
// proto -> core

// Unset optional fields take the core defaults; UNSPECIFIED enums take the default
// enumerator. Throws InvalidInputError for unknown enum values.
ModelInputs FromProto(const v1::ModelSpec& spec);

// FromProto followed by core::ResolveModel (which validates every field).
ResolvedInputs ResolveModelSpec(const v1::ModelSpec& spec);

// The solver and initial state come from the model; unset fields take core defaults.
// keep_orbit_samples and compute_envelopes are left at true: the server always stores
// the orbit and its shape.
core::SteadyStateOptions ToSteadyStateOptions(const v1::SteadyOptions& options,
                                              const ModelInputs& inputs);

// chunk_samples == 0 selects default_chunk_samples. report_events = !omit_events.
core::SimulationOptions ToSimulationOptions(const v1::SimulateRequest& request,
                                            const ModelInputs& inputs,
                                            std::size_t default_chunk_samples);

// Which columns a Simulate stream carries besides t_s. Empty `channels` selects all.
struct ChannelSelection {
  bool x = true, v = true, a = true, damping_force = true, stiffness_force = true,
       region = true;
};
ChannelSelection ToChannelSelection(const google::protobuf::RepeatedField<int>& channels);

// A sweep request as core's spec, over the base model `base` (FromProto of its model).
// The axes' parameters are mapped by name (SWEEP_PARAMETER_X <-> core's "x"); the
// SweepPlan built from the result checks everything else.
core::SweepSpec ToSweepSpec(const v1::SweepRequest& request, const ModelInputs& base);
// Whether the request has an outer axis: a parameter, values or a range.
bool HasOuterAxis(const v1::SweepRequest& request);
// One axis, its parameter mapped by name; an unknown one is recorded as
// "<path>.parameter".
core::SweepParameter FromProto(v1::SweepParameter parameter, const std::string& path,
                               std::vector<core::FieldViolation>* violations);
core::SweepAxis FromProto(const v1::SweepAxis& axis, const std::string& path,
                          std::vector<core::FieldViolation>* violations);

// The solver settings; unknown enum values are recorded under `path` ("model.solver").
core::SolverOptions FromProto(const v1::SolverOptions& solver, const std::string& path,
                              std::vector<core::FieldViolation>* violations);

// Coupled systems (conversion_system.cc). The system as given (core::ValidateSystem
// checks it), and the steady-state options with its solver and initial state.
core::SystemModel FromProto(const v1::SystemSpec& spec);
core::SystemSteadyOptions ToSystemSteadyOptions(const v1::SteadyOptions& options,
                                                const v1::SystemSpec& spec);
core::SystemContinuationSpec ToSystemContinuationSpec(const v1::ContinueRequest& request);
// A system's sweep or branch parameter: its path (`system_parameter`) when given, else
// the gear pair's enum where it means the same (the frequency, the excitation scale).
// Violations are named under `prefix` ("inner", "continuation") and recorded.
core::SystemParameter SystemParameterFromProto(v1::SweepParameter parameter,
                                               const std::string& path,
                                               const core::SystemModel& system,
                                               const std::string& prefix,
                                               core::ViolationCollector* violations);
core::SystemShootingOptions ToSystemShootingOptions(const v1::ShootingOptions& options,
                                                    const v1::SystemSpec& spec);
// Unset options take `defaults` (a Lyapunov call's, or a diagram's).
core::SystemLyapunovOptions ToSystemLyapunovOptions(
    const v1::LyapunovOptions& options, const v1::SystemSpec& spec,
    const core::SystemLyapunovOptions& defaults = core::SystemLyapunovOptions{});
// A system's axis: its values or range (what varies is SystemParameterFromProto's).
core::SweepAxis SystemAxisValues(const v1::SweepAxis& axis);
// A system's diagram: the axis's parameter (SystemParameterFromProto) and values, the
// direction, the options over a diagram's defaults.
core::SystemBifurcationSpec ToSystemBifurcationSpec(const v1::BifurcationRequest& request);
// As ToSimulationOptions, for the request's system (its initial state and solver).
core::SystemSimulationOptions ToSystemSimulationOptions(const v1::SimulateRequest& request,
                                                        std::size_t default_chunk_samples);

// Drivelines (conversion_driveline.cc): the spec as given (core::ResolveDriveline checks
// it), the steady options of its resolved system (its solver; metrics averaged over
// kDrivelineAveragePeriods periods where the motion does not repeat, unless the options
// say otherwise; the strobe tolerance on its coordinate scale), the resolved system as a SystemSpec, a system result read back from
// its proto (what core::DescribeDriveline reads), and the driveline's results.
inline constexpr int kDrivelineAveragePeriods = 300;
core::DrivelineModel FromProto(const v1::DrivelineSpec& spec);
core::SystemSteadyOptions ToDrivelineSteadyOptions(const v1::SteadyOptions& options,
                                                   const v1::DrivelineSpec& spec,
                                                   const core::ResolvedDriveline& resolved);
void ToProto(const core::SystemModel& system, v1::SystemSpec* out);
core::SystemSteadyResult SystemResultFromProto(const v1::SystemSteadyResult& result);
void ToProto(const core::DrivelineResult& result, v1::DrivelineResult* out);
// The driveline's results of a system result, when it has metrics for each of the resolved
// system's coordinates and elements (converged or averaged); nothing otherwise.
void AddDrivelineResult(const core::DrivelineModel& driveline, const core::ResolvedDriveline& resolved,
                        const v1::SystemSteadyResult& result, v1::DrivelineResult* out);

// A driveline's resolved system as a SystemSpec (its solver; no start), under `limits`,
// with the strobe tolerance its steady states take (DrivelineStrobeTolerance); throws
// core::InvalidInputError naming the driveline's fields.
struct ResolvedSystemRequest {
  v1::SystemSpec system;
  double strobe_tolerance = 0.0;
};
ResolvedSystemRequest ResolvedSystemSpec(const v1::DrivelineSpec& driveline, const core::SystemLimits& limits);
// The request as given, or, when its `of` is a driveline, the same request with the
// driveline's resolved system in `system` (and, for steady options that leave it unset,
// the driveline's strobe tolerance): the system calls serve it so (Continue, Lyapunov,
// Bifurcation; their answers in the system's terms, its coordinates named after the
// bodies).
template <class Request>
Request WithResolvedSystem(const Request& request, const core::SystemLimits& limits) {
  if (!request.has_driveline()) return request;
  Request out = request;
  ResolvedSystemRequest resolved = ResolvedSystemSpec(request.driveline(), limits);
  *out.mutable_system() = std::move(resolved.system);
  if constexpr (requires { out.options().has_x_tolerance_m(); }) {
    if (!out.options().has_x_tolerance_m()) out.mutable_options()->set_x_tolerance_m(resolved.strobe_tolerance);
  }
  return out;
}

// The dynamics requests (conversion_dynamics.cc). Unset optional fields take core's
// defaults; the solver and initial state (the guess, the start) come from the model.
core::ShootingOptions ToShootingOptions(const v1::ShootingOptions& options,
                                        const ModelInputs& inputs);
core::ContinuationSpec ToContinuationSpec(const v1::ContinueRequest& request,
                                          const ModelInputs& base);
// `defaults` for the unset fields: a Lyapunov call's, or a diagram's per value.
core::LyapunovOptions ToLyapunovOptions(const v1::LyapunovOptions& options,
                                        const ModelInputs& inputs,
                                        const core::LyapunovOptions& defaults = {});
core::BifurcationSpec ToBifurcationSpec(const v1::BifurcationRequest& request,
                                        const ModelInputs& base);

// ---------------------------------------------------------------------------------
// core -> proto

v1::DampingLaw ToProto(core::DampingLaw law);
v1::SolverKind ToProto(core::SolverKind kind);
v1::ImpactStatus ToProto(core::ImpactStatus status);
v1::SteadyOutcome ToProto(core::SteadyOutcome outcome);
v1::RunOutcome ToProto(core::RunOutcome outcome);
v1::ContactSide ToProto(core::ContactSide side);

void ToProto(const ResolvedInputs& resolved, v1::ResolvedModel* out);

// conversion_mesh.cc: the harmonic lists and the time-varying mesh stiffness.
std::vector<core::HarmonicSpec> HarmonicsFromProto(
    const google::protobuf::RepeatedPtrField<v1::Harmonic>& harmonics);
void HarmonicsToProto(const std::vector<core::HarmonicSpec>& in,
                      google::protobuf::RepeatedPtrField<v1::Harmonic>* out);
core::MeshCycleSpec MeshCycleFromProto(const v1::MeshCycle& mesh);
void MeshCycleToProto(const core::MeshCycleSpec& mesh, v1::MeshCycle* out);
// forcing_cycles and, with a wave, mesh_wave.
void MeshWaveToProto(const core::Model& model, v1::ResolvedModel* out);
void ToProto(const core::OrbitMetrics& metrics, v1::OrbitMetrics* out);
void ToProto(const core::ContactEvent& event, v1::ContactEvent* out);
void ToProto(const core::SolverStatistics& statistics, v1::SolverStatistics* out);
void ToProto(const core::SimulationSummary& summary, v1::SimulateSummary* out);
// What a steady state found (the part SteadyStateResponse and SweepPoint share).
void ToProto(const core::SteadyStateResult& result, v1::SteadyResult* out);
// The orbit's envelopes and events; its samples only when `with_samples`.
void ToProto(const core::SteadyStateResult& result, bool with_samples, v1::OrbitDetail* out);
void ToProto(const std::vector<core::FieldViolation>& violations, v1::InvalidPoint* out);
// The multipliers, stability and grazing of a steady-state or shooting result.
void ToProto(const core::FloquetAnalysis& floquet, v1::SteadyResult* out);
void ToProto(const core::BranchPoint& point, v1::BranchPoint* out);
void ToProto(const core::ContinuationSummary& summary, v1::BranchSummary* out);
void ToProto(const core::LyapunovResult& result, v1::AttractorResult* out);
v1::DiagramDirection ToProto(core::DiagramDirection direction);
void ToProto(const core::SystemSteadyResult& result, v1::SystemSteadyResult* out);
void ToProto(const core::SystemLyapunovResult& result, v1::AttractorResult* out);
void ToProto(const core::SystemBranchPoint& point, v1::BranchPoint* out);
v1::AttractorVerdict ToProto(core::AttractorVerdict verdict);
v1::BranchEvent ToProto(core::BranchEvent event);
// What a gear pair's and a system's Lyapunov results share: outcome, message, exponents
// and their uncertainty (verdict with them, when completed), multiplicity, periods,
// statistics and wall time.
template <typename LyapunovResult>
void AttractorCommonToProto(const LyapunovResult& r, v1::AttractorResult* out) {
  out->set_outcome(ToProto(r.outcome));
  out->set_message(r.message);
  if (r.outcome == core::RunOutcome::kCompleted) {
    out->mutable_exponents()->Assign(r.exponents.begin(), r.exponents.end());
    out->mutable_exponent_uncertainty()->Assign(r.uncertainty.begin(), r.uncertainty.end());
    out->set_verdict(ToProto(r.verdict));
  }
  out->set_multiplicity(r.multiplicity);
  out->set_periods_averaged(r.periods_averaged);
  ToProto(r.statistics, out->mutable_statistics());
  out->set_wall_time_s(r.wall_time_s);
}

// Appends samples [begin, end) of `block` to `out`: t_s always, the rest as selected.
void AppendSamples(const core::SampleBlock& block, std::size_t begin, std::size_t end,
                   const ChannelSelection& channels, v1::SampleColumns* out);
// The same for a system's samples: t_s always; q, v, a and contact for the channels X,
// V, A and REGION (the force channels have no system column).
void AppendSystemSamples(const core::SystemSampleBlock& block, std::size_t begin,
                         std::size_t end, const ChannelSelection& channels,
                         v1::SystemSampleColumns* out);
void ToProto(const core::ClearanceEvent& event, v1::SystemClearanceEvent* out);
void ToProto(const core::SystemSimulationSummary& summary, v1::SimulateSummary* out);

// The inputs as a ModelSpec with every field set (the load given as its load ratio).
v1::ModelSpec ToProto(const ModelInputs& inputs);
// ModelSpec and SteadyOptions with every optional field set to its core default, for
// Describe.
v1::ModelSpec DefaultModelSpec();
v1::LooseGear DefaultLooseGear();
v1::SteadyOptions DefaultSteadyOptions();
v1::ShootingOptions DefaultShootingOptions();
v1::ContinuationOptions DefaultContinuationOptions();  // the optional fields
v1::LyapunovOptions DefaultLyapunovOptions();
v1::LyapunovOptions DefaultDiagramOptions();
// The names of the SweepParameter values ("load_ratio", ...), in the proto's order.
std::vector<std::string> SweepParameterNames();

// ---------------------------------------------------------------------------------
// Errors

struct ProtoFieldViolation {
  std::string field;        // proto path, e.g. "model.gear_pair.module_mm"
  std::string description;  // the rejected value and the allowed range
};

// One violation per core violation; a derived quantity goes into the description.
std::vector<ProtoFieldViolation> ToProtoViolations(const core::InvalidInputError& error);

// "invalid input: field: description; ..." over proto paths.
std::string DescribeViolations(const std::vector<ProtoFieldViolation>& violations);

}  // namespace gearrattle::server
