# End-to-end test of the report: scripts/report.py --quick into a temporary folder, results.csv
# must hold one row per planned run (each naming its driver), and every <img> of index.html must
# load in headless Chromium. With softpipe present (a direct probe run gets it), its runs must
# be in the report (renderer "softpipe"), its skips shown with their reasons, and its series in
# the plots. Slow (it runs every sample's quick sweep per driver and perf_targets): label "slow".
# Exit 77 (SKIP) when Chromium is missing or no backend can run anything.
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME report_page
         COMMAND ${AA_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/test_report_page.py
                 --bin ${CMAKE_BINARY_DIR}/bin --source ${PROJECT_SOURCE_DIR})
# TIMEOUT: the whole test took 209 s (measured: llvmpipe's quick sweep on 2 backends, 56 runs;
# softpipe's on egl, 28 runs; perf_targets; Chromium) beside a full report on the shared 2-core
# machine at load 7-9; the quick report alone took 124 s with softpipe and 60 s without at load
# 3-5. Allow nearly three times the 209 s for CTest's parallel neighbours.
set_tests_properties(report_page PROPERTIES
                     SKIP_RETURN_CODE 77
                     LABELS "slow"
                     TIMEOUT 600
                     ENVIRONMENT "AA_SOURCE_DIR=${PROJECT_SOURCE_DIR};AA_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
