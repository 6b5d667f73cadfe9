# surfel_tools: the tool palette over a narrow interface (no widgets, no GL).
add_library(surfel_tools STATIC basic_tools.cpp shaping_tools.cpp)
target_link_libraries(surfel_tools PUBLIC surfel_model surfel_camera Qt6::Core)
