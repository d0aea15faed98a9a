# The sample folders: a folder of samples/ with main.cpp and sample.json is a sample, named by
# the folder (scripts/sample_folders.py reads the same rule for the Python side). Included by
# samples/CMakeLists.txt (build), tests/samples.cmake (tests) and samples/list_samples.cmake (the
# discovery test).
function(aa_discover_samples root out_var)
  # CONFIGURE_DEPENDS: a folder added later is seen at the next build (not in script mode).
  if(CMAKE_SCRIPT_MODE_FILE)
    file(GLOB _decls ${root}/*/sample.json)
  else()
    file(GLOB _decls CONFIGURE_DEPENDS ${root}/*/sample.json)
  endif()
  list(SORT _decls)
  set(_names)
  foreach(_f IN LISTS _decls)
    get_filename_component(_d ${_f} DIRECTORY)
    if(EXISTS ${_d}/main.cpp)
      get_filename_component(_name ${_d} NAME)
      list(APPEND _names ${_name})
    endif()
  endforeach()
  set(${out_var} ${_names} PARENT_SCOPE)
endfunction()

# Whether samples/<name>/sample.json declares checks (tests/test_samples.py runs them).
function(aa_sample_has_checks root name out_var)
  file(READ ${root}/${name}/sample.json _json)
  string(JSON _checks ERROR_VARIABLE _missing GET "${_json}" checks)
  if(_missing)
    set(${out_var} FALSE PARENT_SCOPE)
  else()
    set(${out_var} TRUE PARENT_SCOPE)
  endif()
endfunction()
