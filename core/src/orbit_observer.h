// Internal: accumulates the metrics of one steady orbit (and optionally its samples)
// from what a propagator reports. The same code serves both solvers.
#pragma once

#include <optional>
#include <vector>

#include "gearrattle/orbit_metrics.h"
#include "propagator.h"
#include "tangent.h"

namespace gearrattle::core::internal {

// What an orbit observer keeps beyond the metrics.
struct OrbitContents {
  bool keep_samples = false;
  bool with_tangent = true;    // carry the monodromy (an averaging pass has no use for it)
  // Every local extremum of x and a (OrbitMetrics::x_envelope, a_envelope). Without them
  // only the critical points that can set an extreme, a peak force or the grazing margin
  // are searched (CriticalPointsCouldMatter), and those metrics come out the same.
  bool with_envelopes = false;
};

class OrbitObserver final : public PropagationObserver {
 public:
  // duration = k T; samples at j duration / sample_count for j < sample_count (the
  // closing sample at `duration` is added by AddClosingSample).
  OrbitObserver(const Model& model, double duration, int sample_count, OrbitContents contents);

  double NextSampleTime() const override;
  void OnSample(const Sample& sample) override;
  void OnContactEvent(const ContactEvent& event) override;
  void OnArc(Region region, double t_begin, double t_end) override;
  bool WantsCriticalPoints() const override { return true; }
  void OnCriticalPoint(CriticalKind kind, const Sample& sample, bool is_maximum) override;
  bool WantsEveryCriticalPoint() const override { return contents_.with_envelopes; }
  bool CriticalPointsCouldMatter(Region region, const MotionRanges& ranges) const override;
  // The orbit's monodromy comes with its metrics: a few closed forms per arc.
  bool WantsTangent() const override { return contents_.with_tangent; }
  void OnArcTransition(const ScaledMatrix2& transition) override {
    tangent_.OnArcTransition(transition);
  }
  void OnSaltation(const Matrix2& saltation) override { tangent_.OnSaltation(saltation); }
  // The power integrals of the rattle metrics.
  bool WantsPower() const override { return true; }
  void OnPower(double input_work_j, double dissipated_j) override {
    input_work_ += input_work_j;
    dissipated_ += dissipated_j;
  }
  const ScaledMatrix2& monodromy() const { return tangent_.monodromy(); }

  void AddClosingSample(const Sample& sample);
  OrbitMetrics Finish();

  SampleBlock& samples() { return samples_; }
  std::vector<ContactEvent>& events() { return events_; }

 private:
  void Consider(const Sample& sample);
  void ConsiderGrazing(const Sample& extremum);
  void FinishRattle();

  const Model& model_;
  double duration_;
  int sample_count_;
  OrbitContents contents_;
  // Of the mesh's levels, which bounds the spring force (the exact solver, which asks,
  // knows only the rectangular wave's two levels).
  double largest_stiffness_;
  int next_sample_ = 0;

  OrbitMetrics metrics_;
  bool have_extremes_ = false;
  double sum_x2_ = 0.0, sum_a2_ = 0.0;
  int rms_count_ = 0;
  double time_in_[3] = {0.0, 0.0, 0.0};  // driven, free, driving
  double input_work_ = 0.0;    // int F x' dt
  double dissipated_ = 0.0;    // int c x'^2 dt
  std::optional<Sample> pending_arc_end_;  // to pair one-sided limits at a switch

  SampleBlock samples_;
  std::vector<ContactEvent> events_;
  TangentAccumulator tangent_;
};

}  // namespace gearrattle::core::internal
