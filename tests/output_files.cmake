# What a run leaves on disk (tests/output_files.py): a failed write (a full disk, simulated with
# RLIMIT_FSIZE) exits 1 naming the user's file and leaves nothing, every output flag, PNG and
# EXR; a failing --check writes its images, bad input none; non-UTF-8 names with --json.
# Exit 77 (SKIP) when none of its programs is built.
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME output_files
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/output_files.py
                 --bin ${CMAKE_BINARY_DIR}/bin)
# TIMEOUT: about 30 runs of programs on 16 x 16 to 64 x 64 scenes, each about a second
# (most of it loading the image module); generous for a loaded 2-core machine.
set_tests_properties(output_files PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS "reliability")
