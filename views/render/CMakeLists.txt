# surfel_render: the GL 3.3 core renderer (no Qt, no link to any GL library:
# every entry point comes from the host's get-proc-address callback).
set(SHADER_DIR ${PROJECT_SOURCE_DIR}/resources/shaders)
set(SHADERS particles.vert particles.frag mesh.vert mesh.frag)
set(SHADER_SOURCE "namespace surfel::render::shaders {\n")
foreach(shader ${SHADERS})
  file(READ ${SHADER_DIR}/${shader} text)
  string(REGEX REPLACE "[.]" "_" id ${shader})
  string(MAKE_C_IDENTIFIER ${id} id)
  string(REGEX REPLACE "_([a-z])" "\\1" id ${id})
  string(SUBSTRING ${id} 0 1 first)
  string(TOUPPER ${first} first)
  string(SUBSTRING ${id} 1 -1 rest)
  # particles_vert -> kParticlesVert
  string(REGEX REPLACE "vert$" "Vert" rest ${rest})
  string(REGEX REPLACE "frag$" "Frag" rest ${rest})
  string(APPEND SHADER_SOURCE "constexpr const char* k${first}${rest} = R\"glsl(${text})glsl\";\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SHADER_DIR}/${shader})
endforeach()
string(APPEND SHADER_SOURCE "}\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/shaders.inc CONTENT "${SHADER_SOURCE}" @ONLY)

add_library(surfel_camera STATIC ../camera.cpp ../picking.cpp)
target_link_libraries(surfel_camera PUBLIC surfel_model)

add_library(surfel_render STATIC
  gl_functions.cpp
  renderer.cpp
)
target_include_directories(surfel_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(surfel_render PUBLIC surfel_camera)

# surfel_render_osmesa: the headless host.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(surfel_render_osmesa STATIC osmesa_context.cpp)
target_link_libraries(surfel_render_osmesa PUBLIC surfel_render PkgConfig::OSMESA)
