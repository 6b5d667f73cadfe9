# surfel_views: the Qt hosts of the renderer (QOpenGLWidget) and their helpers.
add_subdirectory(render)

add_library(surfel_views STATIC
  mesh_worker.cpp
  view_state.cpp
  particle_view.cpp
  software_view.cpp
)
target_link_libraries(surfel_views PUBLIC surfel_render_osmesa Qt6::OpenGLWidgets)
