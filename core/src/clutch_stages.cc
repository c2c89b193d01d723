#include "clutch_stages.h"

#include <algorithm>

namespace gearrattle::core::internal {

void CheckClutchStages(const std::string& field, const std::vector<ClutchStage>& stages,
                       ViolationCollector* v) {
  double knee = -1.0, stiffness = 0.0, damping = 0.0;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const ClutchStage& st = stages[s];
    const std::string at = field + "[" + std::to_string(s) + "]";
    if (v->RequireNonNegative(at + ".knee_rad", st.knee_rad) && !(st.knee_rad > knee)) {
      v->Add(at + ".knee_rad", FormatDouble(st.knee_rad), "> the previous stage's knee, " + FormatDouble(knee));
    }
    const bool k_ok = v->RequireNonNegative(at + ".stiffness_nm_per_rad", st.stiffness_nm_per_rad);
    const bool c_ok = v->RequireNonNegative(at + ".damping_nm_s_per_rad", st.damping_nm_s_per_rad);
    if (k_ok && st.stiffness_nm_per_rad < stiffness) {
      v->Add(at + ".stiffness_nm_per_rad", FormatDouble(st.stiffness_nm_per_rad),
             ">= the previous stage's, " + FormatDouble(stiffness) + " (stages stiffen outwards)");
    }
    if (c_ok && st.damping_nm_s_per_rad < damping) {
      v->Add(at + ".damping_nm_s_per_rad", FormatDouble(st.damping_nm_s_per_rad),
             ">= the previous stage's, " + FormatDouble(damping));
    } else if (k_ok && c_ok && st.stiffness_nm_per_rad == stiffness && st.damping_nm_s_per_rad > damping) {
      v->Add(at + ".stiffness_nm_per_rad", FormatDouble(st.stiffness_nm_per_rad),
             "> the previous stage's, " + FormatDouble(stiffness) +
             ", when the stage adds damping (a stage engages a spring)");
    }
    knee = st.knee_rad;
    stiffness = std::max(stiffness, st.stiffness_nm_per_rad);
    damping = std::max(damping, st.damping_nm_s_per_rad);
  }
}

}  // namespace gearrattle::core::internal
