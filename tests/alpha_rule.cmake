# The one alpha rule (README, "Output files"), per sample: tests/alpha_rule.py. One backend is
# enough: the rule lives in the technique, not in the context.
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME alpha_rule
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/alpha_rule.py
                 --bin ${CMAKE_BINARY_DIR}/bin --backend egl)
set_tests_properties(alpha_rule PROPERTIES SKIP_RETURN_CODE 77 LABELS "samples" TIMEOUT 300)
