# aa_regress on a scene folder the test makes (tests/test_regress.py): a correct folder passes on
# both backends; injected faults fail naming metric and bound; update modes change exactly what
# they say (hashes); 20 SIGKILLs during --update force leave every baseline old or new; bad
# input exits 2 touching nothing; a corrupt baseline is its test's FAIL and the updates rewrite
# it; a malformed scene is its own ERROR row while the good ones run; aa_regress's own inputs
# (bounds file, results.json, --out, unwritable folders) are refused before rendering.
# Exit 77 (SKIP) when no GL backend renders.
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME regress_harness
         COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_regress.py --bin ${CMAKE_BINARY_DIR}/bin)
# TIMEOUT: measured 100 s alone and 216 s inside `bash run.sh test` (ctest -j2) on the shared
# 2-core machine under load: about 60 runs of aa_regress on 3 small scenes, 20 killed ones
# included; most of each run is process start-up (the image module), not rendering. The parts
# corrupt, scenes and inputs (about 45 more runs, most refused before rendering) take about
# 65 s: the whole script measured 130 s and 156 s through ctest, 240 s beside other builds.
set_tests_properties(regress_harness PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS "reliability")
