# surfel_tools: the tool palette over a narrow interface (no widgets, no GL, no views).
add_library(surfel_tools STATIC basic_tools.cpp shaping_tools.cpp stretch_tool.cpp stroke_tools.cpp)
target_link_libraries(surfel_tools PUBLIC surfel_model Qt6::Core)   # no views: tools see the scene through ToolContext
