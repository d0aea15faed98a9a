# Scene motion (rotation and translation over the shutter) and the reference's time integral.
aa_add_test(test_scene_motion test_scene_motion.cpp LIBS aa_scene)
aa_add_test(test_reference_motion test_reference_motion.cpp LIBS aa_reference)
# The GL side of motion: its own binary (test_gl's main, one run per backend) so that test_gl's
# file list stays as it is.
add_executable(test_gl_motion test_gl_main.cpp test_gl_motion.cpp)
target_link_libraries(test_gl_motion PRIVATE aa_gl aa_reference aa_scene aa_image aa_core
                      Catch2::Catch2)
# The time loop with its static-scene optimisations: motion_blur's technique.
target_link_libraries(test_gl_motion PRIVATE aa_technique_motion_blur)
target_include_directories(test_gl_motion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(_backend osmesa egl)
  add_test(NAME gl_motion_${_backend} COMMAND test_gl_motion --backend ${_backend} --use-colour no)
  set_tests_properties(gl_motion_${_backend} PROPERTIES SKIP_RETURN_CODE 77 LABELS "gl")
endforeach()
