# The GL layer (common/gl): contexts, FBOs, the scene renderer, accumulation, the capability
# probe. One binary, registered once per backend: `test_gl --backend B` prints "SKIP: reason"
# and exits 77 when the backend is unavailable (not built, no display). gl_mixed runs the test
# that renders with both backends in one process.
add_executable(test_gl test_gl_main.cpp test_gl_context.cpp test_gl_render.cpp test_gl_accum.cpp
                       test_gl_filter.cpp)
target_link_libraries(test_gl PRIVATE aa_gl aa_scene aa_image aa_core Catch2::Catch2
                      nlohmann_json::nlohmann_json)
# test_gl_accum.cpp's passes go through accum_jitter's loop.
target_link_libraries(test_gl PRIVATE aa_technique_accum_jitter)
target_include_directories(test_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(_backend osmesa egl)
  aa_add_gl_test(gl_${_backend} COMMAND test_gl --backend ${_backend} --use-colour no LABELS gl)
endforeach()
aa_add_gl_test(gl_mixed COMMAND test_gl --backend osmesa,egl --use-colour no "[mixed]" LABELS gl)
