# Issue 9's start-up work, checked by behaviour (tests/test_startup.py): the image module is
# loaded on the first image and not before, the start-up log, and PROGRAM --serve.
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME startup
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_startup.py
                 --bin ${CMAKE_BINARY_DIR}/bin --source ${PROJECT_SOURCE_DIR})
set_tests_properties(startup PROPERTIES TIMEOUT 300 LABELS "reliability")
