# The samples' checks.py state what was measured on llvmpipe (its 4 sample positions, its smooth
# lines), so they run on llvmpipe; every driver runs tests/driver_checks.py (driver_checks.cmake).
# End-to-end tests of the samples through their --json results: GL output against the
# reference's emulation (same sample positions and weights) and against the exact reference.
# One CTest entry per sample folder that declares checks (samples/<name>/sample.json) and per
# backend; a backend that cannot run is a SKIP (exit 77).
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
include(${PROJECT_SOURCE_DIR}/samples/discover.cmake)
aa_discover_samples(${PROJECT_SOURCE_DIR}/samples _samples)
foreach(_sample IN LISTS _samples)
  aa_sample_has_checks(${PROJECT_SOURCE_DIR}/samples ${_sample} _has_checks)
  if(NOT _has_checks)
    continue()
  endif()
  foreach(_backend osmesa egl)
    aa_add_gl_test(sample_${_sample}_${_backend}
                   COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_samples.py
                           --bin ${CMAKE_BINARY_DIR}/bin --sample ${_sample} --backend ${_backend}
                   LABELS samples TIMEOUT 600 DRIVERS llvmpipe)
  endforeach()
endforeach()

# Adding a sample is adding a folder: a trivial one made in a temporary copy of samples/ must be
# found by CMake's and the scripts' discovery alike (tests/test_sample_discovery.py).
add_test(NAME sample_discovery
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_sample_discovery.py
                 --cmake ${CMAKE_COMMAND} --source ${PROJECT_SOURCE_DIR})
set_tests_properties(sample_discovery PROPERTIES LABELS "samples" TIMEOUT 120)

# The technique files keep their shape: the judge stays out, the page's markers are there.
add_test(NAME technique_files
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_technique_files.py
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties(technique_files PROPERTIES LABELS "samples;fast" TIMEOUT 60)
