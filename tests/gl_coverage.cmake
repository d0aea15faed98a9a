# The exact-coverage shader (common/gl/coverage_shader.h) against the reference's exact areas,
# once per backend (SKIP, exit 77, where the backend is unavailable).
add_executable(test_gl_coverage test_gl_main.cpp test_gl_coverage.cpp)
target_link_libraries(test_gl_coverage PRIVATE aa_gl aa_reference aa_scene aa_image aa_core
                      Catch2::Catch2 nlohmann_json::nlohmann_json)
target_include_directories(test_gl_coverage PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(_backend osmesa egl)
  aa_add_gl_test(gl_coverage_${_backend}
                 COMMAND test_gl_coverage --backend ${_backend} --use-colour no LABELS gl)
endforeach()
