# cmake -DAA_SAMPLES_ROOT=<folder> -P list_samples.cmake: prints the samples CMake would build,
# one per line, "<name> checks" for those with checks (tests/test_sample_discovery.py).
include(${CMAKE_CURRENT_LIST_DIR}/discover.cmake)
aa_discover_samples(${AA_SAMPLES_ROOT} _samples)
foreach(_s IN LISTS _samples)
  aa_sample_has_checks(${AA_SAMPLES_ROOT} ${_s} _c)
  if(_c)
    message(NOTICE "${_s} checks")
  else()
    message(NOTICE "${_s}")
  endif()
endforeach()
