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

file(GLOB _test_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_p IN LISTS _test_parts)
  include(${_p})
endforeach()
