# surfel: the editor and the headless command line in one executable.
add_library(surfel_cli STATIC
  cli.cpp
  cli_support.cpp
  cli_scene.cpp
  cli_output.cpp
)
target_link_libraries(surfel_cli PUBLIC surfel_model surfel_model_io surfel_render_osmesa Qt6::Gui)

# the open scene: solver thread, undo history (no widgets, so the soak test
# builds it under ThreadSanitizer)
add_library(surfel_document STATIC document.cpp undo_state.cpp)
target_link_libraries(surfel_document PUBLIC surfel_model_io Qt6::Gui)
target_include_directories(surfel_document PUBLIC ${PROJECT_SOURCE_DIR})

add_library(surfel_editor STATIC
  autosave.cpp
  jobs.cpp
  view_input.cpp
  keys_dialog.cpp
  main_window.cpp
  solid_panel.cpp
  solver_panel.cpp
  tool_panel.cpp
  window_settings.cpp
  world_panel.cpp
)
find_package(Qt6 6.4 REQUIRED COMPONENTS Charts)
target_link_libraries(surfel_editor PUBLIC surfel_document surfel_views surfel_tools surfel_model_io Qt6::Widgets Qt6::Concurrent Qt6::Charts)
target_include_directories(surfel_editor PUBLIC ${PROJECT_SOURCE_DIR})

# the embedded default scene, for the editor and the command line
qt_add_resources(surfel_editor "surfel_resources"
  PREFIX "/"
  BASE ${PROJECT_SOURCE_DIR}/resources
  FILES
    ${PROJECT_SOURCE_DIR}/resources/scenes/default.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/weld.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/cut.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/crease.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/stretch.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/handle.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/sphere-to-torus.surfel
    ${PROJECT_SOURCE_DIR}/resources/scenes/drape.surfel
    ${PROJECT_SOURCE_DIR}/resources/icons/select.png
    ${PROJECT_SOURCE_DIR}/resources/icons/add.png
    ${PROJECT_SOURCE_DIR}/resources/icons/move.png
    ${PROJECT_SOURCE_DIR}/resources/icons/orient.png
    ${PROJECT_SOURCE_DIR}/resources/icons/delete.png
    ${PROJECT_SOURCE_DIR}/resources/icons/solid.png
    ${PROJECT_SOURCE_DIR}/resources/icons/weld.png
    ${PROJECT_SOURCE_DIR}/resources/icons/cut.png
    ${PROJECT_SOURCE_DIR}/resources/icons/crease.png
    ${PROJECT_SOURCE_DIR}/resources/icons/stretch.png
    ${PROJECT_SOURCE_DIR}/resources/icons/heat.png
)

qt_add_executable(surfel main.cpp)
target_link_libraries(surfel PRIVATE surfel_cli surfel_editor)
target_compile_definitions(surfel PRIVATE SURFEL_VERSION="${PROJECT_VERSION}")
