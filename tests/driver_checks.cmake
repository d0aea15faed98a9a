# Every sample's --check judges or refuses, on every driver and backend (tests/driver_checks.py):
# an exit 0 without a prediction fails. The driver matrix's sample half (tests/CMakeLists.txt).
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
foreach(_backend osmesa egl)
  aa_add_gl_test(driver_checks_${_backend}
                 COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/driver_checks.py
                         --bin ${CMAKE_BINARY_DIR}/bin --backend ${_backend}
                 LABELS samples TIMEOUT 900)
endforeach()
