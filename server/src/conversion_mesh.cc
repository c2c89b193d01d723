// Proto <-> core for the harmonic lists and the time-varying mesh stiffness
// (GearPair.mesh_cycle, ResolvedModel.mesh_wave); the rest of the model is in
// conversion.cc.
#include "conversion.h"

namespace gearrattle::server {

std::vector<core::HarmonicSpec> HarmonicsFromProto(
    const google::protobuf::RepeatedPtrField<v1::Harmonic>& harmonics) {
  std::vector<core::HarmonicSpec> out;
  out.reserve(static_cast<std::size_t>(harmonics.size()));
  for (const v1::Harmonic& h : harmonics) out.push_back({h.order(), h.amplitude(), h.phase_rad()});
  return out;
}

void HarmonicsToProto(const std::vector<core::HarmonicSpec>& in,
                      google::protobuf::RepeatedPtrField<v1::Harmonic>* out) {
  for (const core::HarmonicSpec& h : in) {
    v1::Harmonic* x = out->Add();
    x->set_order(h.order);
    x->set_amplitude(h.amplitude);
    x->set_phase_rad(h.phase_rad);
  }
}

core::MeshCycleSpec MeshCycleFromProto(const v1::MeshCycle& m) {
  core::MeshCycleSpec out;  // the defaults, overwritten field by field when set
  if (m.has_mesh_frequency_hz()) out.mesh_frequency_hz = m.mesh_frequency_hz();
  if (m.has_contact_ratio()) out.contact_ratio = m.contact_ratio();
  if (m.has_single_tooth_stiffness_n_per_m()) {
    out.single_tooth_stiffness_n_per_m = m.single_tooth_stiffness_n_per_m();
  }
  if (m.has_double_tooth_stiffness_n_per_m()) {
    out.double_tooth_stiffness_n_per_m = m.double_tooth_stiffness_n_per_m();
  }
  if (m.has_mesh_phase_rad()) out.mesh_phase_rad = m.mesh_phase_rad();
  if (m.has_driven_side_phase_rad()) out.driven_side_phase_rad = m.driven_side_phase_rad();
  if (m.has_addendum_coefficient()) out.addendum_coefficient = m.addendum_coefficient();
  if (m.has_centre_distance_mm()) out.centre_distance_mm = m.centre_distance_mm();
  out.transmission_error_harmonics = HarmonicsFromProto(m.transmission_error_harmonics());
  if (m.has_fourier_terms()) out.fourier_terms = m.fourier_terms();
  return out;
}

void MeshCycleToProto(const core::MeshCycleSpec& m, v1::MeshCycle* x) {
  x->set_mesh_frequency_hz(m.mesh_frequency_hz);
  if (m.contact_ratio) x->set_contact_ratio(*m.contact_ratio);
  if (m.single_tooth_stiffness_n_per_m) {
    x->set_single_tooth_stiffness_n_per_m(*m.single_tooth_stiffness_n_per_m);
  }
  if (m.double_tooth_stiffness_n_per_m) {
    x->set_double_tooth_stiffness_n_per_m(*m.double_tooth_stiffness_n_per_m);
  }
  x->set_mesh_phase_rad(m.mesh_phase_rad);
  x->set_driven_side_phase_rad(m.driven_side_phase_rad);
  x->set_addendum_coefficient(m.addendum_coefficient);
  if (m.centre_distance_mm) x->set_centre_distance_mm(*m.centre_distance_mm);
  HarmonicsToProto(m.transmission_error_harmonics, x->mutable_transmission_error_harmonics());
  x->set_fourier_terms(m.fourier_terms);
}

void MeshWaveToProto(const core::Model& m, v1::ResolvedModel* out) {
  out->set_forcing_cycles(m.forcing_cycles);
  if (!m.mesh) return;
  v1::ResolvedMeshWave* w = out->mutable_mesh_wave();
  w->set_mesh_cycles(m.mesh->mesh_cycles);
  w->set_single_pair_n_per_m(m.mesh->single_pair_n_per_m);
  w->set_double_pair_n_per_m(m.mesh->double_pair_n_per_m);
  w->set_contact_ratio(m.mesh->contact_ratio);
  w->set_mesh_phase_rad(m.mesh->mesh_phase_rad);
  w->set_driven_side_phase_rad(m.mesh->driven_side_phase_rad);
  w->set_fourier_terms(m.mesh->fourier_terms);
  w->set_mean_stiffness_n_per_m(m.mesh->MeanStiffness());
}

}  // namespace gearrattle::server
