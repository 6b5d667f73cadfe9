# Tests: one Qt Test executable per area, driven by ctest.
# Labels: unit (model), image (headless rendering), gui (widgets, offscreen), cli,
# stress (the thread-sanitizer job runs these).
function(surfel_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} Qt6::Test)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endfunction()

surfel_test(test_potentials SOURCES model/test_potentials.cpp LIBS surfel_model LABELS unit)
surfel_test(test_neighbours SOURCES model/test_neighbours.cpp LIBS surfel_model LABELS unit)
surfel_test(test_integrators SOURCES model/test_integrators.cpp LIBS surfel_model LABELS unit)
surfel_test(test_relax SOURCES model/test_relax.cpp LIBS surfel_model LABELS unit)
surfel_test(test_solver_host SOURCES model/test_solver_host.cpp LIBS surfel_model LABELS "unit;stress")
surfel_test(test_creation SOURCES model/test_creation.cpp LIBS surfel_model LABELS unit)
surfel_test(test_triangulate SOURCES model/test_triangulate.cpp LIBS surfel_model LABELS unit)
surfel_test(test_mesh_io SOURCES model/test_mesh_io.cpp LIBS surfel_model_io LABELS unit)
target_compile_definitions(test_mesh_io PRIVATE SURFEL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
surfel_test(test_scene_io SOURCES model/test_scene_io.cpp LIBS surfel_model_io LABELS unit)
surfel_test(test_render SOURCES image/test_render.cpp LIBS surfel_render_osmesa Qt6::Gui LABELS image)
target_compile_definitions(test_render PRIVATE SURFEL_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/image/baselines")
surfel_test(test_views SOURCES views/test_views.cpp LIBS surfel_views LABELS gui)
surfel_test(test_editor SOURCES app/test_editor.cpp LIBS surfel_editor LABELS gui)
surfel_test(test_cli SOURCES app/test_cli.cpp LIBS Qt6::Core LABELS cli)
target_compile_definitions(test_cli PRIVATE SURFEL_EXE="$<TARGET_FILE:surfel>")
add_dependencies(test_cli surfel)

if(SURFEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
