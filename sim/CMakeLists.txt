# The records a sweep emits (samples, point summaries, estimates): header-only,
# so the store keeps and serves them without linking the physics.
tapsim_cc_header_library(NAME tapsim_sim_records
  HDRS sweep/sample.h sweep/estimate.h)

tapsim_cc_library(NAME tapsim_sim
  SRCS
    bed.cc
    checkpoint.cc
    checkpoint_fields.cc
    geometry/container.cc
    rng/philox.cc
    spatial/cell_list.cc
    analysis/packing_fraction.cc
    analysis/supports.cc
    analysis/arches.cc
    analysis/overlaps.cc
    analysis/packing_xyz.cc
    models/initial_column.cc
    models/model_params.cc
    models/tapping_model.cc
    models/monte_carlo/mc_deposition.cc
    models/monte_carlo/monte_carlo_model.cc
    models/pseudodynamics/contact_geometry.cc
    models/pseudodynamics/deposit_check.cc
    models/pseudodynamics/pd_deposition.cc
    models/pseudodynamics/pseudodynamics_model.cc
    models/granular_dynamics/dem.cc
    models/granular_dynamics/dem_pair_kernel.cc
    models/granular_dynamics/history_supports.cc
    models/granular_dynamics/granular_dynamics_model.cc
    models/granular_dynamics/restitution.cc
    models/drop_and_roll/sphere_geometry.cc
    models/drop_and_roll/dr_deposition.cc
    models/drop_and_roll/mc_compaction.cc
    models/drop_and_roll/deposit_check_3d.cc
    models/drop_and_roll/hybrid_model.cc
    sweep/presets.cc
    sweep/statistics.cc
    sweep/sweep_spec.cc
    sweep/task_run.cc
    sweep/spec_hash.cc
  DEPS tapsim_sim_records Eigen3::Eigen absl::status absl::statusor
  PRIVATE_DEPS tapsim_util absl::strings absl::flat_hash_map)

# Every path of the DEM's pair law rounds alike: no fused multiply-add, even
# where a target (AVX-512F) or a -march would allow it (dem_pair_kernel.h).
set_source_files_properties(
  models/granular_dynamics/dem.cc models/granular_dynamics/dem_pair_kernel.cc
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_sim_test
    SRCS
      checkpoint_test.cc
      rng/philox_test.cc
      spatial/cell_list_test.cc
      analysis/packing_fraction_test.cc
      analysis/supports_test.cc
      analysis/arches_test.cc
      analysis/overlaps_test.cc
      analysis/packing_xyz_test.cc
      models/monte_carlo/mc_deposition_test.cc
      models/pseudodynamics/contact_geometry_test.cc
      models/pseudodynamics/pd_deposition_test.cc
      models/granular_dynamics/dem_test.cc
      models/granular_dynamics/granular_dynamics_model_test.cc
      models/drop_and_roll/sphere_geometry_test.cc
      models/drop_and_roll/dr_deposition_test.cc
      models/saved_state_format_test.cc
      sweep/statistics_test.cc
      sweep/sweep_spec_test.cc
      sweep/task_run_test.cc
      sweep/spec_hash_test.cc
    DEPS tapsim_sim)
endif()
