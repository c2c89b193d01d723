#include "model_flags.h"

#include <string>

#include "number_parsing.h"

namespace gearrattle::cli {
namespace {

constexpr const char* kModelGroup = "Model (unset flags take the server's defaults)";
constexpr const char* kSolverGroup = "Solver";

// A double flag stored as value / divisor, e.g. micrometres -> metres with divisor 1e6
// (dividing two exact numbers rounds once; multiplying by 1e-6 would round twice).
CLI::Option* AddDoubleFlag(CLI::App* command, const std::string& flag,
                           std::optional<double>* target, const std::string& help,
                           double divisor = 1.0) {
  return command
      ->add_option_function<std::string>(
          flag,
          [flag, target, divisor](const std::string& text) {
            *target = ParseFiniteDouble(flag, text) / divisor;
          },
          help)
      ->type_name("X");
}

CLI::Option* AddIntFlag(CLI::App* command, const std::string& flag, std::optional<int>* target,
                        const std::string& help) {
  return command
      ->add_option_function<std::string>(
          flag, [flag, target](const std::string& text) { *target = ParseInt(flag, text); }, help)
      ->type_name("N");
}

CLI::Option* AddChoiceFlag(CLI::App* command, const std::string& flag,
                           std::optional<std::string>* target, const std::string& help) {
  return command
      ->add_option_function<std::string>(
          flag, [target](const std::string& text) { *target = text; }, help)
      ->type_name("NAME");
}

}  // namespace

void AddModelFlags(CLI::App* command, ModelInputs* inputs) {
  AddChoiceFlag(command, "--damping", &inputs->damping,
                "nonlinear (GSND, damping only in contact) | linear (GSLD); default nonlinear")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--load-ratio", &inputs->load_ratio,
                "alpha = F_m / F_p, non-zero (default 0.5)")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--force-amplitude", &inputs->force_amplitude_n,
                "F_p (N) > 0, instead of --load-ratio")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--mean-force", &inputs->mean_force_n,
                "F_m (N), default 600; negative loads the coast side")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--driving-mean-torque", &inputs->driving_mean_torque_nm,
                "T_em (N m) on the pinion; the torques replace the forces")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--driving-torque-amplitude", &inputs->driving_torque_amplitude_nm,
                "T_ep (N m)")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--load-mean-torque", &inputs->load_mean_torque_nm, "T_dm (N m)")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--load-torque-amplitude", &inputs->load_torque_amplitude_nm, "T_dp (N m)")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--frequency-hz", &inputs->frequency_hz,
                "excitation frequency (Hz) > 0, default 20")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--phase-rad", &inputs->phase_rad, "phi_0 (rad), default 0")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--module-mm", &inputs->module_mm, "module (mm), default 2")
      ->group(kModelGroup);
  AddIntFlag(command, "--pinion-teeth", &inputs->pinion_teeth, "default 25")->group(kModelGroup);
  AddIntFlag(command, "--gear-teeth", &inputs->gear_teeth, "default 46")->group(kModelGroup);
  AddDoubleFlag(command, "--pinion-inertia", &inputs->pinion_inertia_kg_m2,
                "(kg m^2), default 1.39e-4")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--gear-inertia", &inputs->gear_inertia_kg_m2, "(kg m^2), default 1.63e-4")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--pressure-angle-deg", &inputs->pressure_angle_deg,
                "(degrees), default 20")
      ->group(kModelGroup);
  CLI::Option* backlash_um = AddDoubleFlag(command, "--half-backlash-um", &inputs->half_backlash_m,
                                           "b (micrometres), default 50; total backlash 2b", 1e6)
                                 ->group(kModelGroup);
  AddDoubleFlag(command, "--half-backlash-m", &inputs->half_backlash_m,
                "b (m), instead of --half-backlash-um")
      ->group(kModelGroup)
      ->excludes(backlash_um);
  AddDoubleFlag(command, "--mesh-stiffness", &inputs->mesh_stiffness_n_per_m,
                "k_m (N/m), default 1e8")
      ->group(kModelGroup);
  AddDoubleFlag(command, "--damping-ratio", &inputs->damping_ratio, "zeta in [0, 1), default 0.05")
      ->group(kModelGroup);
  CLI::Option* x0_um =
      AddDoubleFlag(command, "--x0-um", &inputs->x0_m, "x(0) (micrometres), default 0", 1e6)
          ->group(kModelGroup);
  AddDoubleFlag(command, "--x0-m", &inputs->x0_m, "x(0) (m), instead of --x0-um")
      ->group(kModelGroup)
      ->excludes(x0_um);
  AddDoubleFlag(command, "--v0", &inputs->v0_m_s, "x'(0) (m/s), default 0")->group(kModelGroup);

  AddChoiceFlag(command, "--solver", &inputs->solver, "exact (default) | cvode")
      ->group(kSolverGroup);
  AddChoiceFlag(command, "--cvode-method", &inputs->cvode_method,
                "adams (default) | bdf; with --solver cvode")
      ->group(kSolverGroup);
  AddDoubleFlag(command, "--rtol", &inputs->relative_tolerance,
                "CVODE relative tolerance > 0, default 1e-10")
      ->group(kSolverGroup);
  AddDoubleFlag(command, "--atol-m", &inputs->absolute_tolerance_m,
                "CVODE absolute tolerance on x (m) > 0, default 1e-15")
      ->group(kSolverGroup);
}

void AddSteadyFlags(CLI::App* command, ModelInputs* inputs) {
  AddIntFlag(command, "--max-periods", &inputs->max_periods,
             "give up (not_converged) after this many periods, default 2000")
      ->group("Steady state");
  AddIntFlag(command, "--max-multiplicity", &inputs->max_multiplicity,
             "largest period-k orbit looked for, default 16")
      ->group("Steady state");
}

}  // namespace gearrattle::cli
