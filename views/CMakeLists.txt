# surfel_views: the Qt hosts of the renderer (QOpenGLWidget) and their helpers.
add_subdirectory(render)

add_library(surfel_views STATIC
  mesh_worker.cpp
  particle_view.cpp
)
target_link_libraries(surfel_views PUBLIC surfel_render Qt6::OpenGLWidgets)
