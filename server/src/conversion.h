// The one place where proto messages become core structs and back. Everything else in
// the server speaks core types; nothing else includes both a .pb.h and a core header
// for the purpose of copying fields.
//
// Error conventions: conversion throws core::InvalidInputError for input it rejects
// itself (an unknown enum value, a sweep parameter that does not exist, a conflict the
// core structs cannot express). Its field names are proto paths already; core's own
// violations use core names ("gear_pair.module_mm") and ToProtoViolations() renames
// both kinds alike, so callers never care where a violation came from.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"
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
// enumerator. Throws InvalidInputError for unknown enum values and for mean_force_n
// given together with torques (the torques fix F_m; silently ignoring the user's F_m
// would compute something other than what was asked).
ModelInputs FromProto(const v1::ModelSpec& spec);

// FromProto followed by core::ResolveModel (which validates every field).
ResolvedInputs ResolveModelSpec(const v1::ModelSpec& spec);

// The solver and initial state come from the model; unset fields take core defaults.
// keep_orbit_samples is left at true: the server always stores the orbit.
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

// A sweep axis; `path` is the proto field ("inner" or "outer") used in violations.
// Checks what core::RunSweep would (non-empty, finite, integer teeth counts) so that
// the whole request is rejected up front with proto field names.
core::SweepAxis ToSweepAxis(const v1::SweepAxis& axis, std::string_view path,
                            const ModelInputs& base);
// An outer axis is present when it names a parameter or lists values.
bool HasAxis(const v1::SweepAxis& axis);
core::ContinuationDirection ToContinuation(v1::Continuation continuation);

// The core field a sweep parameter overrides ("loading.load_ratio"), for renaming a
// point's violations to the axis that produced the value.
std::string CoreFieldOf(core::SweepParameter parameter);

// ---------------------------------------------------------------------------------
// core -> proto

v1::DampingLaw ToProto(core::DampingLaw law);
v1::SolverKind ToProto(core::SolverKind kind);
v1::ImpactStatus ToProto(core::ImpactStatus status);
v1::SteadyOutcome ToProto(core::SteadyOutcome outcome);
v1::RunOutcome ToProto(core::RunOutcome outcome);
v1::ContactSide ToProto(core::ContactSide side);

void ToProto(const ResolvedInputs& resolved, v1::ResolvedModel* out);
void ToProto(const core::OrbitMetrics& metrics, v1::OrbitMetrics* out);
void ToProto(const core::ContactEvent& event, v1::ContactEvent* out);
void ToProto(const core::SolverStatistics& statistics, v1::SolverStatistics* out);
void ToProto(const core::State& state, v1::StrobePoint* out);
void ToProto(const core::SimulationSummary& summary, v1::SimulateSummary* out);

// Appends samples [begin, end) of `block` to `out`: t_s always, the rest as selected.
void AppendSamples(const core::SampleBlock& block, std::size_t begin, std::size_t end,
                   const ChannelSelection& channels, v1::SampleColumns* out);

// The result part of a SteadyStateResponse (outcome through wall_time_s, orbit
// included); the model, cache key and cache_hit are the caller's: they depend on the
// request, not on the computation a cache entry stands for.
void ToProto(const core::SteadyStateResult& result, v1::SteadyStateResponse* out);

// A ModelSpec and SteadyOptions with every optional field set to its core default
// (the load given as the default load ratio), for Describe.
v1::ModelSpec DefaultModelSpec();
v1::SteadyOptions DefaultSteadyOptions();

// ---------------------------------------------------------------------------------
// Errors

struct ProtoFieldViolation {
  std::string field;        // proto path, e.g. "model.gear_pair.module_mm"
  std::string description;  // the rejected value and the allowed range
};

// Core field name -> proto field path ("gear_pair.x" -> "model.gear_pair.x",
// "steady.max_periods" -> "options.max_periods", "block_size" -> "chunk_samples", ...).
// Names that are proto paths already pass through unchanged.
std::string ToProtoFieldPath(std::string_view core_field);

// One violation per core violation, renamed. `renames` (core field -> proto path) is
// applied first: a sweep uses it to attribute a swept field to its axis value.
struct FieldRename {
  std::string core_field;
  std::string proto_path;
};
std::vector<ProtoFieldViolation> ToProtoViolations(const core::InvalidInputError& error,
                                                   const std::vector<FieldRename>& renames = {});

// "invalid input: field: description; ..." over proto paths.
std::string DescribeViolations(const std::vector<ProtoFieldViolation>& violations);

}  // namespace gearrattle::server
