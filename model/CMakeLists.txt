# surfel_model: the particle world and its solver thread. Pure C++ and Eigen.
add_library(surfel_model STATIC
  params.cpp
  param_table.cpp
  pair_kernel.cpp
  pair_batch.cpp
  particles.cpp
  neighbours.cpp
  force_field.cpp
  thread_governor.cpp
  integrators.cpp
  world.cpp
  world_sleep.cpp
  snapshot.cpp
  solver_host.cpp
  step_guard.cpp
  guarded_run.cpp
  stability.cpp
  spatial_index.cpp
  triangulate.cpp
  umbrella.cpp
  mesh_repair.cpp
  mesh_layers.cpp
  subdivide.cpp
  creation.cpp
  adaptive_spacing.cpp
  fit.cpp
  fit_cleanup.cpp
  fit_measures.cpp
  fit_paper.cpp
  fit_samples.cpp
  sample_surface.cpp
  analysis.cpp
  sculpt.cpp
  solids.cpp
  timeline.cpp
  scenes/generators.cpp
  scenes/figures.cpp
)
target_include_directories(surfel_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(surfel_model PUBLIC Eigen3::Eigen Threads::Threads)
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(surfel_model PUBLIC OpenMP::OpenMP_CXX)
endif()
# -ffp-contract=off: the same results with or without FMA contraction across builds
target_compile_options(surfel_model PRIVATE -ffp-contract=off)

# surfel_model_io: scene files (JSON through QtCore, atomic saves).
add_library(surfel_model_io STATIC
  io/scene_file.cpp
  io/mesh_io.cpp
  io/point_readers.cpp
  io/mesh_export.cpp
  io/safe_file.cpp
)
target_link_libraries(surfel_model_io PUBLIC surfel_model Qt6::Core assimp::assimp)
# the chunked pair kernel: without errno from sqrt and with selects in place
# of branches the loop vectorises (no argument is negative; IEEE results are
# unchanged)
set_source_files_properties(pair_batch.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
