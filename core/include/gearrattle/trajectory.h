// What a run produces: samples of the motion and contact events, delivered to a
// sink in bounded blocks so that memory does not grow with the length of a run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gearrattle/types.h"

namespace gearrattle::core {

struct State {
  double x_m = 0.0;    // dynamic transmission error
  double v_m_s = 0.0;  // its rate
};

// One sample of the motion. The forces are the two terms of the left-hand side of the
// equation of motion: damping f_c(x) x' and stiffness k f_k(x).
struct Sample {
  double t_s = 0.0;
  double x_m = 0.0;
  double v_m_s = 0.0;
  double a_m_s2 = 0.0;
  double damping_force_n = 0.0;
  double stiffness_force_n = 0.0;
  Region region = Region::kFreeFlight;
};

// Columnar block of samples (the layout the service streams).
struct SampleBlock {
  std::vector<double> t_s, x_m, v_m_s, a_m_s2, damping_force_n, stiffness_force_n;
  std::vector<std::int8_t> region;  // -1 driven contact, 0 free flight, +1 driving contact

  std::size_t size() const { return t_s.size(); }
  bool empty() const { return t_s.empty(); }
  void clear();
  void reserve(std::size_t n);
  void push_back(const Sample& sample);
  Sample at(std::size_t i) const;
};

// A region switch: the teeth touch (enter) or separate (leave) on one side.
struct ContactEvent {
  double t_s = 0.0;
  ContactSide side = ContactSide::kDriving;
  ContactTransition transition = ContactTransition::kEnter;
  double v_m_s = 0.0;  // velocity at the switch (impact velocity on entry)
};

// Receives a run's output. Calls arrive in time order from the solving thread; a sink
// may block (the service uses that for back-pressure).
class TrajectorySink {
 public:
  virtual ~TrajectorySink() = default;
  virtual void OnSamples(const SampleBlock& block) = 0;
  virtual void OnContactEvent(const ContactEvent& event) = 0;
};

// Keeps everything in memory: for tests and short runs only.
class CollectingSink : public TrajectorySink {
 public:
  void OnSamples(const SampleBlock& block) override;
  void OnContactEvent(const ContactEvent& event) override { events.push_back(event); }

  SampleBlock samples;
  std::vector<ContactEvent> events;
};

}  // namespace gearrattle::core
