# aa_regress: the visual regression harness for folders of scene files (README, "Regress your
# own scenes"). It drives the samples (the techniques) through their --batch workers (core/worker.h), so the list of
# techniques is the list of sample folders.
include(${PROJECT_SOURCE_DIR}/samples/discover.cmake)
aa_discover_samples(${PROJECT_SOURCE_DIR}/samples _aa_regress_techniques)
find_package(ZLIB REQUIRED) # the CRC of the provenance chunk in baseline PNGs
add_executable(aa_regress main.cpp regress.cpp config.cpp baseline.cpp faults.cpp report.cpp)
target_link_libraries(aa_regress PRIVATE aa_reference aa_image aa_scene aa_core CLI11::CLI11
                      nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
target_include_directories(aa_regress PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
string(REPLACE ";" "\\;" _aa_regress_list "${_aa_regress_techniques}")
target_compile_definitions(aa_regress PRIVATE
  "AA_REGRESS_TECHNIQUES=\"${_aa_regress_list}\""
  "AA_REGRESS_BOUNDS_FILE=\"${CMAKE_CURRENT_SOURCE_DIR}/bounds.json\""
  "AA_SUITE_VERSION=\"${PROJECT_VERSION}\"")
# For aa_add_regress_tests (AaRegress.cmake): the techniques of a scene without a sidecar.
set(AA_REGRESS_TECHNIQUES ${_aa_regress_techniques} CACHE INTERNAL "aa_regress's techniques")
include(${CMAKE_CURRENT_SOURCE_DIR}/AaRegress.cmake)
