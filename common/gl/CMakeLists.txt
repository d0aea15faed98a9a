# aa_gl: headless GL contexts (EGL always, OSMesa when found), FBOs, the scene renderer, the
# accumulation buffer and the capability probe. GL entry points are loaded per context (see
# functions.h), so libOpenGL and libOSMesa in one process are safe. libOSMesa is opened on demand
# (context_osmesa.cpp), by the runtime name of the library pkg-config found.
add_library(aa_gl STATIC
  context.cpp
  context_egl.cpp
  framebuffer.cpp
  shader.cpp
  scene_renderer.cpp
  accumulator.cpp
  fullscreen_pass.cpp
  msaa_resolve.cpp
  grating_surface.cpp
  sprite_surface.cpp
  proc_address.cpp
  caps.cpp
  coverage_shader.cpp
  smooth_strokes.cpp
  brush_strokes.cpp)
target_link_libraries(aa_gl PUBLIC aa_geometry aa_scene aa_image aa_core glm::glm
                      nlohmann_json::nlohmann_json OpenGL::EGL OpenGL::OpenGL ${CMAKE_DL_LIBS})
if(OSMESA_FOUND)
  target_sources(aa_gl PRIVATE context_osmesa.cpp)
  target_include_directories(aa_gl PRIVATE ${OSMESA_INCLUDE_DIRS})
  # libOSMesa.so (the -dev link) -> its soname file, e.g. .../libOSMesa.so.8, which the runtime
  # package alone provides.
  find_library(AA_OSMESA_DEV_LIBRARY NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
  file(REAL_PATH "${AA_OSMESA_DEV_LIBRARY}" _osmesa_real)
  string(REGEX REPLACE "(\\.so\\.[0-9]+)\\..*$" "\\1" _osmesa_soname "${_osmesa_real}")
  message(STATUS "OSMesa opened at run time from ${_osmesa_soname}")
  target_compile_definitions(aa_gl PUBLIC AA_HAVE_OSMESA=1
                             PRIVATE AA_OSMESA_LIBRARY="${_osmesa_soname}")
else()
  target_compile_definitions(aa_gl PUBLIC AA_HAVE_OSMESA=0)
endif()
