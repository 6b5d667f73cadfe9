# Tests: one Qt Test executable per area, driven by ctest.
# Labels: unit (model), image (headless rendering), gui (widgets, offscreen), tools
# (the tools through a fake view, solver running; also run beside a busy process), cli,
# stress (the thread-sanitizer job runs these), long (whole scene runs of
# minutes under the sanitizers: Release only, to keep CI short), live (a
# minute of the live editor on each fit: Release only, once).
# the sanitizer job builds only what it runs: unit tests that are not long
add_custom_target(sanitizer_unit_tests)
function(surfel_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS;FUNCTIONS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if("unit" IN_LIST T_LABELS AND NOT "long" IN_LIST T_LABELS)
    add_dependencies(sanitizer_unit_tests ${name})
  endif()
  target_link_libraries(${name} PRIVATE ${T_LIBS} Qt6::Test)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name} ${T_FUNCTIONS})
  # recovery files and settings (recent files, window layout) of the editor
  # tests stay in the build tree
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "OMP_NUM_THREADS=1;QT_QPA_PLATFORM=offscreen;SURFEL_RECOVERY_DIR=${CMAKE_CURRENT_BINARY_DIR}/recovery;QTEST_FUNCTION_TIMEOUT=1200000;XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config")
endfunction()

# Another ctest test of an executable built by surfel_test that runs only
# the given test functions, so that ctest runs them beside the rest.
function(surfel_test_part name exe)
  cmake_parse_arguments(T "" "" "FUNCTIONS;LABELS" ${ARGN})
  add_test(NAME ${name} COMMAND ${exe} ${T_FUNCTIONS})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "OMP_NUM_THREADS=1;QT_QPA_PLATFORM=offscreen;SURFEL_RECOVERY_DIR=${CMAKE_CURRENT_BINARY_DIR}/recovery;QTEST_FUNCTION_TIMEOUT=1200000;XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config")
endfunction()

surfel_test(test_potentials SOURCES model/test_potentials.cpp LIBS surfel_model LABELS unit)
surfel_test(test_neighbours SOURCES model/test_neighbours.cpp LIBS surfel_model LABELS unit)
surfel_test(test_thread_governor SOURCES model/test_thread_governor.cpp LIBS surfel_model LABELS unit)
surfel_test(test_integrators SOURCES model/test_integrators.cpp LIBS surfel_model LABELS unit)
surfel_test(test_stability SOURCES model/test_stability.cpp LIBS surfel_model LABELS unit)
surfel_test(test_scale SOURCES model/test_scale.cpp LIBS surfel_model LABELS unit)
surfel_test(test_generators SOURCES model/test_generators.cpp LIBS surfel_model LABELS "unit;long" FUNCTIONS shapes)
# the large lattices in two halves of a few minutes each, which ctest starts
# first (COST) so that they run beside the rest instead of after it
surfel_test_part(test_generators_large test_generators FUNCTIONS large:sheet-20000 large:sphere-20000 LABELS "unit;long")
surfel_test_part(test_generators_largest test_generators FUNCTIONS large:cylinder-20000 large:torus-20000 LABELS "unit;long")
surfel_test_part(test_generators_100k_closed test_generators FUNCTIONS largestRelaxed:sphere-100000 largestRelaxed:torus-100000 LABELS "unit;long")
surfel_test_part(test_generators_100k_open test_generators FUNCTIONS largestRelaxed:sheet-100000 largestRelaxed:cylinder-100000 LABELS "unit;long")
set_tests_properties(test_generators_large test_generators_largest PROPERTIES COST 400)
set_tests_properties(test_generators_100k_closed test_generators_100k_open PROPERTIES COST 600)
set_tests_properties(test_generators PROPERTIES COST 200)
surfel_test(test_sleep SOURCES model/test_sleep.cpp LIBS surfel_model LABELS unit)
surfel_test(test_adaptive_spacing SOURCES model/test_adaptive_spacing.cpp LIBS surfel_model_io LABELS unit)
surfel_test(test_relax SOURCES model/test_relax.cpp LIBS surfel_model LABELS "unit;long")
surfel_test(test_solver_host SOURCES model/test_solver_host.cpp LIBS surfel_model LABELS "unit;stress")
surfel_test(test_solids SOURCES model/test_solids.cpp LIBS surfel_model LABELS unit)
surfel_test(test_figures SOURCES model/test_figures.cpp LIBS surfel_model LABELS "unit;long")
surfel_test(test_creation SOURCES model/test_creation.cpp LIBS surfel_model LABELS unit)
surfel_test(test_fit SOURCES model/test_fit.cpp LIBS surfel_model LABELS unit)
surfel_test(test_sample_surface SOURCES model/test_sample_surface.cpp LIBS surfel_model LABELS unit)
surfel_test(test_fit_scans SOURCES model/test_fit_scans.cpp LIBS surfel_model_io LABELS "unit;long")
target_compile_definitions(test_fit_scans PRIVATE SURFEL_SAMPLES="${PROJECT_SOURCE_DIR}/resources/samples")
surfel_test(test_triangulate SOURCES model/test_triangulate.cpp LIBS surfel_model LABELS unit)
surfel_test(test_subdivide SOURCES model/test_subdivide.cpp LIBS surfel_model LABELS unit)
surfel_test(test_exports SOURCES model/test_exports.cpp LIBS surfel_model_io LABELS "unit;long")
surfel_test(test_blender SOURCES model/test_blender.cpp LIBS surfel_model_io LABELS "unit;long")
surfel_test(test_mesh_io SOURCES model/test_mesh_io.cpp LIBS surfel_model_io LABELS unit)
target_compile_definitions(test_mesh_io PRIVATE SURFEL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
surfel_test(test_bad_input SOURCES model/test_bad_input.cpp LIBS surfel_model_io LABELS unit)
target_compile_definitions(test_bad_input PRIVATE SURFEL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
surfel_test(test_scene_io SOURCES model/test_scene_io.cpp LIBS surfel_model_io LABELS unit)
surfel_test(test_param_table SOURCES model/test_param_table.cpp LIBS surfel_model_io LABELS unit)
surfel_test(test_render SOURCES image/test_render.cpp LIBS surfel_render_osmesa Qt6::Gui LABELS image)
target_compile_definitions(test_render PRIVATE SURFEL_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/image/baselines")
surfel_test(test_views SOURCES views/test_views.cpp LIBS surfel_views LABELS gui)
surfel_test(test_editor SOURCES app/test_editor.cpp LIBS surfel_editor LABELS gui)
target_compile_definitions(test_editor PRIVATE SURFEL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
surfel_test(test_tools SOURCES app/test_tools.cpp LIBS surfel_editor LABELS gui)
surfel_test(test_solid_panel SOURCES app/test_solid_panel.cpp LIBS surfel_editor LABELS gui)
surfel_test(test_window SOURCES app/test_window.cpp LIBS surfel_editor LABELS gui)
# a minute of the live editor on each fit: in the release run only (label
# live), not again beside the busy process
# four fits a minute each, in two halves that run beside the other tests
surfel_test(test_live_fit SOURCES app/test_live_fit.cpp LIBS surfel_editor LABELS live
  FUNCTIONS fitsHoldTheirTopologyForAMinuteLive:torus-3k fitsHoldTheirTopologyForAMinuteLive:kitten)
surfel_test_part(test_live_fit_open test_live_fit
  FUNCTIONS fitsHoldTheirTopologyForAMinuteLive:fin fitsHoldTheirTopologyForAMinuteLive:half LABELS live)
target_compile_definitions(test_live_fit PRIVATE SURFEL_SAMPLES="${PROJECT_SOURCE_DIR}/resources/samples")
set_tests_properties(test_live_fit test_live_fit_open PROPERTIES COST 150)
# the tools' outcomes through a fake context (no widgets): label tools, run
# by the release ctest with the rest
surfel_test(test_tool_outcomes SOURCES tools/test_tool_outcomes.cpp LIBS surfel_document surfel_tools surfel_camera
  LABELS tools)
target_compile_definitions(test_tool_outcomes PRIVATE SURFEL_SCENES="${PROJECT_SOURCE_DIR}/resources/scenes")
surfel_test(test_tool_cut SOURCES tools/test_tool_cut.cpp LIBS surfel_document surfel_tools surfel_camera
  LABELS tools)
target_compile_definitions(test_tool_cut PRIVATE SURFEL_SCENES="${PROJECT_SOURCE_DIR}/resources/scenes")
surfel_test(test_tool_drags SOURCES tools/test_tool_drags.cpp LIBS surfel_document surfel_tools surfel_camera
  LABELS tools)
target_compile_definitions(test_tool_drags PRIVATE SURFEL_SCENES="${PROJECT_SOURCE_DIR}/resources/scenes")
surfel_test(test_tool_scale SOURCES tools/test_tool_scale.cpp LIBS surfel_document surfel_tools surfel_camera
  LABELS tools)
# the whole chain on a real scan: fit, tool strokes, export, read back
surfel_test(test_chain SOURCES tools/test_chain.cpp LIBS surfel_document surfel_tools surfel_camera surfel_model_io
  LABELS tools)
surfel_test(test_soak SOURCES app/test_soak.cpp LIBS surfel_document LABELS stress)
add_executable(crash_helper app/crash_helper.cpp)
target_link_libraries(crash_helper PRIVATE surfel_editor)
surfel_test(test_recovery SOURCES app/test_recovery.cpp LIBS surfel_editor LABELS gui)
target_compile_definitions(test_recovery PRIVATE SURFEL_CRASH_HELPER="$<TARGET_FILE:crash_helper>")
add_dependencies(test_recovery crash_helper)
surfel_test(test_cli SOURCES app/test_cli.cpp LIBS Qt6::Core LABELS cli)
target_compile_definitions(test_cli PRIVATE SURFEL_EXE="$<TARGET_FILE:surfel>"
  SURFEL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
surfel_test(test_cli_files SOURCES app/test_cli_files.cpp LIBS Qt6::Core LABELS cli)
target_compile_definitions(test_cli_files PRIVATE SURFEL_EXE="$<TARGET_FILE:surfel>")
surfel_test(test_cli_options SOURCES app/test_cli_options.cpp LIBS Qt6::Gui LABELS cli)
target_compile_definitions(test_cli_options PRIVATE SURFEL_EXE="$<TARGET_FILE:surfel>")
add_dependencies(test_cli surfel)
add_dependencies(test_cli_files surfel)
add_dependencies(test_cli_options surfel)
# the README's figures against the commands beside them
surfel_test(test_readme SOURCES app/test_readme.cpp LIBS Qt6::Core LABELS cli)
target_compile_definitions(test_readme PRIVATE SURFEL_EXE="$<TARGET_FILE:surfel>" SURFEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_readme surfel)

# A clean checkout has no timing history, so ctest would start the tests in
# the order above and the longest could start last; the costs (seconds in
# Release on a 2-core machine) let it start them first and pack the cores.
# Each test runs its solver on one thread unless it asks for more
# (OMP_NUM_THREADS=1 above): ctest runs them side by side, and two tests of
# two OpenMP threads each on two cores wait on each other's spinning threads
# at every barrier (the fit took 311 s instead of 81 beside another test).
# Tests of the thread count set it themselves.
set_tests_properties(test_fit PROPERTIES COST 160)
set_tests_properties(test_fit_scans PROPERTIES COST 170)
set_tests_properties(test_cli PROPERTIES COST 55)
set_tests_properties(test_cli_files PROPERTIES COST 30)
set_tests_properties(test_stability PROPERTIES COST 32)
set_tests_properties(test_soak test_sleep test_recovery test_figures PROPERTIES COST 15)

if(SURFEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
