# Stored images (reference_images/README.md): the suite's own scene folder scenes/ regressed by
# aa_regress, one test per scene x technique (tools/aa_regress/AaRegress.cmake). Each test checks
# its images against the exact reference (bounds: tools/aa_regress/bounds.json) and against the
# baselines recorded for this renderer and CPU vendor in reference_images/baselines/ (the exact
# reference itself, technique 'reference', against reference_images/baselines/reference/). A
# renderer with no recorded baselines still gets the exact-reference check; `bash run.sh goldens`
# records its baselines.
include(${PROJECT_SOURCE_DIR}/tools/aa_regress/AaRegress.cmake)
# Once per driver of the matrix (tests/CMakeLists.txt): each renderer has its own baselines.
foreach(_driver IN LISTS AA_TEST_DRIVERS)
  set(_env GALLIUM_DRIVER=${_driver})
  if(_driver STREQUAL "default")
    set(_env "")
  endif()
  aa_add_regress_tests(${PROJECT_SOURCE_DIR}/scenes PREFIX reference_images_${_driver}
                       BASELINES ${PROJECT_SOURCE_DIR}/reference_images/baselines
                       ENVIRONMENT ${_env} LABELS driver_${_driver})
endforeach()
