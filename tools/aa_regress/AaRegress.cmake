# aa_add_regress_tests(DIR [BASELINES dir] [BACKENDS b...] [PREFIX name] [TECHNIQUES t...]
#                      [ENVIRONMENT VAR=value...] [LABELS l...])
#
# One CTest test per scene x technique of the scene folder DIR, each running
#   aa_regress DIR --filter <scene>/<technique> --out <build>/regress/<prefix>/<scene>.<technique>
# so `ctest -R`, `ctest -j`, `ctest --output-junit` and CTest's dashboard mode work on them.
# The techniques of a scene are those its sidecar (<scene>.regress.json) names, else TECHNIQUES,
# else every technique this build of the suite has (AA_REGRESS_TECHNIQUES, set by the suite's
# tools/aa_regress/CMakeLists.txt); a user's project that knows none gets one test per scene.
# aa_regress is the suite's target when there is one, else AA_REGRESS_EXECUTABLE, else found on
# PATH. Exit 77 (every run skipped: no GL backend) is a SKIP. ENVIRONMENT is set for every test
# (GALLIUM_DRIVER=softpipe: the driver matrix, with PREFIX naming the driver); LABELS are added.
#
# From a user's project (README, "Regress your own scenes"):
#   set(AA_REGRESS_EXECUTABLE /path/to/aa-suite/build/bin/aa_regress)
#   include(/path/to/aa-suite/tools/aa_regress/AaRegress.cmake)
#   aa_add_regress_tests(${CMAKE_CURRENT_SOURCE_DIR}/my_scenes)
function(aa_add_regress_tests dir)
  cmake_parse_arguments(R "" "BASELINES;PREFIX" "BACKENDS;TECHNIQUES;ENVIRONMENT;LABELS" ${ARGN})
  get_filename_component(dir "${dir}" ABSOLUTE)
  if(NOT R_PREFIX)
    get_filename_component(R_PREFIX "${dir}" NAME)
  endif()
  if(TARGET aa_regress)
    set(_exe $<TARGET_FILE:aa_regress>)
  elseif(AA_REGRESS_EXECUTABLE)
    set(_exe ${AA_REGRESS_EXECUTABLE})
  else()
    find_program(_aa_regress_exe aa_regress REQUIRED)
    set(_exe ${_aa_regress_exe})
  endif()
  set(_default ${R_TECHNIQUES})
  if(NOT _default AND DEFINED AA_REGRESS_TECHNIQUES)
    set(_default ${AA_REGRESS_TECHNIQUES})
  endif()
  set(_extra)
  if(R_BASELINES)
    get_filename_component(R_BASELINES "${R_BASELINES}" ABSOLUTE)
    list(APPEND _extra --baselines ${R_BASELINES})
  endif()
  if(R_BACKENDS)
    string(REPLACE ";" "," _b "${R_BACKENDS}")
    list(APPEND _extra --backend ${_b})
  endif()
  # CONFIGURE_DEPENDS: a scene or sidecar added later is seen at the next build.
  file(GLOB _scenes CONFIGURE_DEPENDS ${dir}/*.json)
  list(SORT _scenes)
  foreach(_f IN LISTS _scenes)
    get_filename_component(_file ${_f} NAME)
    if(_file MATCHES "\\.regress\\.json$" OR _file STREQUAL "regress.lists.json")
      continue()
    endif()
    string(REGEX REPLACE "\\.json$" "" _scene ${_file})
    set(_techniques ${_default})
    if(EXISTS ${dir}/${_scene}.regress.json)
      file(READ ${dir}/${_scene}.regress.json _json)
      string(JSON _n ERROR_VARIABLE _none LENGTH "${_json}" techniques)
      if(NOT _none)
        set(_techniques)
        math(EXPR _last "${_n} - 1")
        foreach(_i RANGE ${_last})
          string(JSON _t MEMBER "${_json}" techniques ${_i})
          list(APPEND _techniques ${_t})
        endforeach()
      endif()
    endif()
    if(NOT _techniques)
      set(_techniques "*")
    endif()
    foreach(_t IN LISTS _techniques)
      set(_name "regress:${R_PREFIX}/${_scene}")
      set(_tag "${_scene}")
      if(NOT _t STREQUAL "*")
        string(APPEND _name "/${_t}")
        string(APPEND _tag ".${_t}")
      endif()
      add_test(NAME ${_name}
               COMMAND ${_exe} ${dir} --filter "${_scene}/${_t}" ${_extra}
                       --out ${CMAKE_BINARY_DIR}/regress/${R_PREFIX}/${_tag})
      set_tests_properties(${_name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "regress;${R_LABELS}")
      if(R_ENVIRONMENT)
        set_tests_properties(${_name} PROPERTIES ENVIRONMENT "${R_ENVIRONMENT}")
      endif()
    endforeach()
  endforeach()
  # A sidecar without its scene (a typo) gets a test of its own, which aa_regress fails as bad
  # input naming it: otherwise no test's --filter would select it and it would go unnoticed.
  file(GLOB _sidecars CONFIGURE_DEPENDS ${dir}/*.regress.json)
  foreach(_f IN LISTS _sidecars)
    get_filename_component(_file ${_f} NAME)
    string(REGEX REPLACE "\\.regress\\.json$" "" _scene ${_file})
    if(NOT EXISTS ${dir}/${_scene}.json)
      add_test(NAME "regress:${R_PREFIX}/${_scene}"
               COMMAND ${_exe} ${dir} --filter "${_scene}/*" ${_extra}
                       --out ${CMAKE_BINARY_DIR}/regress/${R_PREFIX}/${_scene})
      set_tests_properties("regress:${R_PREFIX}/${_scene}" PROPERTIES LABELS "regress")
    endif()
  endforeach()
endfunction()
