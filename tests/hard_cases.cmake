# Hard cases for numerical stability (tests/hard_cases.py): slivers, sub-pixel triangles, ties on
# pixel corners/centres/sample points, shared edges, 1e5/1e7 offsets, primitives at 1e10 outside
# or across the view (1e10, 8e11), near/far 1e6, 256 and 1024 passes, zero-length lines, sub-pixel
# points, what the written files hold, a 16384^2 frame refused at once. Each case states its
# expectation. On every driver of the matrix (softpipe, egl: 72 passed, 21 skipped: legacy
# accumulation on EGL, imageLoad accumulation on GL 3.3, smooth ranges).
find_program(AA_PYTHON3 NAMES python3 REQUIRED)
foreach(_backend osmesa egl)
  aa_add_gl_test(hard_cases_${_backend}
                 COMMAND ${AA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/hard_cases.py
                         --bin ${CMAKE_BINARY_DIR}/bin --backend ${_backend}
                 LABELS samples TIMEOUT 600)
endforeach()
