# libgearrattle_core: the numerics. Pure C++ (Eigen, SUNDIALS): no gRPC, no protobuf,
# no logging.
add_library(gearrattle_core
  src/cvode_integrator.cc
  src/cvode_propagator.cc
  src/gear_pair_branch.cc
  src/contact_motion.cc
  src/clutch_stages.cc
  src/driveline_parameter.cc
  src/driveline_resolution.cc
  src/driveline_results.cc
  src/continuation.cc
  src/exact_propagator.cc
  src/free_flight_motion.cc
  src/input_error.cc
  src/model.cc
  src/mesh_cycle.cc
  src/mesh_stiffness.cc
  src/loose_gear.cc
  src/force_cuts.cc
  src/orbit_observer.cc
  src/orbit_pass.cc
  src/periodic_orbit.cc
  src/stroboscopic_map.cc
  src/propagator.cc
  src/sample_grid.cc
  src/run_up.cc
  src/sample_schedule.cc
  src/simulate.cc
  src/solver_options.cc
  src/spectrum.cc
  src/steady_state.cc
  src/period_detection.cc
  src/lyapunov.cc
  src/averaged_orbit.cc
  src/bifurcation.cc
  src/sweep.cc
  src/sweep_parameter.cc
  src/sweep_plan.cc
  src/system_arc.cc
  src/system_cvode_propagator.cc
  src/system_dynamics.cc
  src/system_exact_propagator.cc
  src/system_bifurcation.cc
  src/system_branch.cc
  src/system_continuation.cc
  src/system_lyapunov.cc
  src/system_orbit_observer.cc
  src/system_period_map.cc
  src/system_parameter.cc
  src/system_simulate.cc
  src/system_steady_state.cc
  src/strobe_accelerator.cc
  src/system_strobe.cc
  src/system_sweep_plan.cc
  src/system_validation.cc
  src/tangent.cc
  src/trajectory.cc
  src/types.cc
  src/version.cc
)
add_library(gearrattle::core ALIAS gearrattle_core)
target_include_directories(gearrattle_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(gearrattle_core PUBLIC cxx_std_20)
target_link_libraries(gearrattle_core
  PUBLIC Threads::Threads
  PRIVATE Eigen3::Eigen SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared
          gearrattle::warnings)
set_target_properties(gearrattle_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
