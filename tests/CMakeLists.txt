# Catch2 v2 unit tests, registered with CTest. Each concern adds its tests in tests/<concern>.cmake
# with aa_add_test(<name> <sources...> LIBS <libs...>).
find_package(Catch2 2 REQUIRED)
add_library(aa_catch_main STATIC catch_main.cpp)
target_link_libraries(aa_catch_main PUBLIC Catch2::Catch2 PRIVATE aa_core)

function(aa_add_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE aa_catch_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name} --use-colour no)
  # Tests print "SKIP: reason" and exit 77 when the driver lacks a capability.
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "${T_LABELS}"
                       ENVIRONMENT "AA_SOURCE_DIR=${PROJECT_SOURCE_DIR};AA_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endfunction()

# The system's Python 3 first (the other parts' find_program calls reuse this one): the test
# scripts import Debian's python3-openimageio, which a python3 earlier on PATH (pyenv, a venv)
# does not see.
find_program(AA_PYTHON3 NAMES python3 HINTS /usr/bin REQUIRED)

# The driver matrix: the GL tests run once per Mesa driver, the driver in the test's name
# (gl_egl_softpipe) and in its labels (driver_softpipe), chosen by GALLIUM_DRIVER. Both drivers
# ship in libgl1-mesa-dri; a context whose renderer is not the one asked for refuses (SKIP, with
# both names: common/gl/context.cpp), so a driver that cannot start is never measured as another.
# zink (over lavapipe) is left out: it did not start on EGL surfaceless here (README, "Drivers").
# "default" is a driver entry too: no GALLIUM_DRIVER, whatever the machine gives (a GPU through
# EGL device): -DAA_TEST_DRIVERS="default;llvmpipe;softpipe" on a machine with one.
set(AA_TEST_DRIVERS "llvmpipe;softpipe" CACHE STRING "Mesa drivers the GL tests run on")

# aa_add_gl_test(<name> COMMAND <cmd...> [LABELS <labels...>] [TIMEOUT <s>] [DRIVERS <d...>]):
# one CTest entry per driver of AA_TEST_DRIVERS (or of DRIVERS among them), named
# <name>_<driver>, skipped (exit 77) where it says SKIP.
function(aa_add_gl_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "COMMAND;LABELS;DRIVERS" ${ARGN})
  set(_drivers ${AA_TEST_DRIVERS})
  if(T_DRIVERS)
    set(_drivers "")
    foreach(_d IN LISTS T_DRIVERS)
      if(_d IN_LIST AA_TEST_DRIVERS)
        list(APPEND _drivers ${_d})
      endif()
    endforeach()
  endif()
  foreach(_driver IN LISTS _drivers)
    add_test(NAME ${name}_${_driver} COMMAND ${T_COMMAND})
    set_tests_properties(${name}_${_driver} PROPERTIES SKIP_RETURN_CODE 77
                         LABELS "${T_LABELS};driver_${_driver}")
    if(NOT _driver STREQUAL "default")
      set_tests_properties(${name}_${_driver} PROPERTIES ENVIRONMENT "GALLIUM_DRIVER=${_driver}")
    endif()
    if(T_TIMEOUT)
      set_tests_properties(${name}_${_driver} PROPERTIES TIMEOUT ${T_TIMEOUT})
    endif()
  endforeach()
endfunction()

file(GLOB _test_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_p IN LISTS _test_parts)
  include(${_p})
endforeach()

# The fast tier (`ctest -L fast`, `bash run.sh test-fast`): the unit tests and, on llvmpipe, the
# GL tests and driver_checks (every sample's --check once per backend: the smoke run), the
# technique files' shape and the worker's two clients: 27 tests, 12 s wall on the 2 cores when
# quiet, 37 s at load 7. test_scene_limits is left out: its limits take 9 s. `bash run.sh test`
# and CI run every tier.
get_property(_aa_tests DIRECTORY PROPERTY TESTS)
foreach(_t IN LISTS _aa_tests)
  if((_t MATCHES "^test_" AND NOT _t STREQUAL "test_scene_limits") OR
     _t MATCHES "^(gl_.*|driver_checks_.*)_llvmpipe$" OR _t MATCHES "^gl_motion_")
    set_property(TEST ${_t} APPEND PROPERTY LABELS fast)
  endif()
endforeach()
