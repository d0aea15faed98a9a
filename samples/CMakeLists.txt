# One program per sample folder (samples/discover.cmake): samples/<name>/main.cpp against common/.
include(${CMAKE_CURRENT_SOURCE_DIR}/discover.cmake)
aa_discover_samples(${CMAKE_CURRENT_SOURCE_DIR} AA_SAMPLES)
set(AA_SAMPLES ${AA_SAMPLES} CACHE INTERNAL "the sample folders")
foreach(_name IN LISTS AA_SAMPLES)
  add_executable(${_name} ${CMAKE_CURRENT_SOURCE_DIR}/${_name}/main.cpp)
  target_link_libraries(${_name} PRIVATE aa_app)
endforeach()
