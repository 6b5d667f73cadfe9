# surfel: the executable (headless subcommands now, the editor later).
add_library(surfel_cli STATIC
  cli.cpp
)
target_link_libraries(surfel_cli PUBLIC surfel_model surfel_model_io surfel_render_osmesa Qt6::Gui)

qt_add_executable(surfel main.cpp)
qt_add_resources(surfel "surfel_resources"
  PREFIX "/"
  BASE ${PROJECT_SOURCE_DIR}/resources
  FILES ${PROJECT_SOURCE_DIR}/resources/scenes/default.surfel
)
target_link_libraries(surfel PRIVATE surfel_cli)
target_compile_definitions(surfel PRIVATE SURFEL_VERSION="${PROJECT_VERSION}")
