# Benchmarks: executables that print figures and write CSV and charts.
# Not run by ctest (timings are not tests).
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets Charts)
add_executable(bench_solver bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE surfel_model Qt6::Widgets Qt6::Charts)

add_executable(bench_surface bench_surface.cpp)
target_link_libraries(bench_surface PRIVATE surfel_render_osmesa)

# CGAL's reconstruction runs beside the fit as its peer when CGAL is
# installed; the product itself never links CGAL.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  include(CGAL_Eigen3_support)
endif()
if(CGAL_FOUND AND TARGET CGAL::Eigen3_support)
  add_executable(bench_fit bench_fit.cpp fit_models.cpp cgal_peers.cpp)
  target_link_libraries(bench_fit PRIVATE CGAL::CGAL CGAL::Eigen3_support)
  message(STATUS "bench_fit: CGAL ${CGAL_VERSION} as the fit's peer")
else()
  add_executable(bench_fit bench_fit.cpp fit_models.cpp cgal_peers_absent.cpp)
  message(STATUS "bench_fit: CGAL not found, the fit runs without peers")
endif()
target_link_libraries(bench_fit PRIVATE surfel_model_io Qt6::Widgets Qt6::Charts)

# the editor at scale (needs a display with OpenGL: run under xvfb-run)
add_executable(bench_editor bench_editor.cpp)
target_link_libraries(bench_editor PRIVATE surfel_editor)

add_executable(bench_integrators bench_integrators.cpp)
target_link_libraries(bench_integrators PRIVATE surfel_model Qt6::Widgets Qt6::Charts)

add_executable(bench_active bench_active.cpp)
target_link_libraries(bench_active PRIVATE surfel_model Qt6::Widgets Qt6::Charts)

add_executable(bench_spacing bench_spacing.cpp)
target_link_libraries(bench_spacing PRIVATE surfel_model Qt6::Widgets Qt6::Charts)
