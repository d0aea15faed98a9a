# The --batch worker and its client (core/worker.h), on a program made for it.
add_executable(worker_program ${CMAKE_CURRENT_SOURCE_DIR}/worker_program.cpp)
target_link_libraries(worker_program PRIVATE aa_core CLI11::CLI11)
target_include_directories(worker_program PRIVATE ${PROJECT_SOURCE_DIR}/common)
aa_add_test(test_worker test_worker.cpp LIBS aa_core)
add_dependencies(test_worker worker_program)
target_compile_definitions(test_worker PRIVATE AA_WORKER_PROGRAM="$<TARGET_FILE:worker_program>")

# The Python client (scripts/aa_worker.py) on the same program.
add_test(NAME aa_worker_client
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_aa_worker.py --bin ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(aa_worker_client PROPERTIES LABELS "fast" TIMEOUT 120)
