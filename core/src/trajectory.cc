#include "gearrattle/trajectory.h"

namespace gearrattle::core {

void SampleBlock::clear() {
  t_s.clear();
  x_m.clear();
  v_m_s.clear();
  a_m_s2.clear();
  damping_force_n.clear();
  stiffness_force_n.clear();
  region.clear();
}

void SampleBlock::reserve(std::size_t n) {
  t_s.reserve(n);
  x_m.reserve(n);
  v_m_s.reserve(n);
  a_m_s2.reserve(n);
  damping_force_n.reserve(n);
  stiffness_force_n.reserve(n);
  region.reserve(n);
}

void SampleBlock::push_back(const Sample& sample) {
  t_s.push_back(sample.t_s);
  x_m.push_back(sample.x_m);
  v_m_s.push_back(sample.v_m_s);
  a_m_s2.push_back(sample.a_m_s2);
  damping_force_n.push_back(sample.damping_force_n);
  stiffness_force_n.push_back(sample.stiffness_force_n);
  region.push_back(static_cast<std::int8_t>(sample.region));
}

Sample SampleBlock::at(std::size_t i) const {
  return Sample{t_s[i],           x_m[i],
                v_m_s[i],         a_m_s2[i],
                damping_force_n[i], stiffness_force_n[i],
                static_cast<Region>(region[i])};
}

void CollectingSink::OnSamples(const SampleBlock& block) {
  for (std::size_t i = 0; i < block.size(); ++i) samples.push_back(block.at(i));
}

}  // namespace gearrattle::core
