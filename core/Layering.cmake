# The core's layering, checked on every build (core/CMakeLists.txt runs this script before
# riser_core compiles): a file in folder F may include only headers of the folders allowed for F.
# Data flows up this list; nothing below run/ sees the step loop, scene/ sees no solver.
#
#   cmake -DCORE_DIR=<dir> [-DSTAMP=<file>] -P Layering.cmake
#
# Fails (FATAL_ERROR) naming every file and include against the direction, or a folder that has
# no line here. tests/core/test_layering.cpp runs it on a copy with a wrong include.
set(_allowed_util      util)
set(_allowed_params    params util)
set(_allowed_scene     scene params util)
set(_allowed_physics   physics util)
set(_allowed_particles particles physics scene params util)
set(_allowed_dsmc      dsmc particles physics scene params util)
set(_allowed_gas       gas particles physics scene params util)
set(_allowed_io        io gas dsmc particles physics scene params util)
set(_allowed_run       run io gas dsmc particles physics scene params util)

if(NOT CORE_DIR)
  message(FATAL_ERROR "Layering.cmake: pass -DCORE_DIR=<the core directory>")
endif()
file(GLOB_RECURSE _files RELATIVE ${CORE_DIR} ${CORE_DIR}/*.hpp ${CORE_DIR}/*.cpp)
set(_errors "")
foreach(_f ${_files})
  string(REGEX MATCH "^[^/]+" _folder "${_f}")
  if(_folder STREQUAL _f)
    continue()  # a file directly in core/ (none today)
  endif()
  if(NOT DEFINED _allowed_${_folder})
    string(APPEND _errors "  core/${_f}: folder core/${_folder}/ has no line in core/Layering.cmake\n")
    continue()
  endif()
  file(STRINGS ${CORE_DIR}/${_f} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]core/")
  foreach(_inc ${_includes})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[\"<]core/([^/\">]+)/.*$" "\\1" _to "${_inc}")
    list(FIND _allowed_${_folder} "${_to}" _at)
    if(_at EQUAL -1)
      string(STRIP "${_inc}" _inc)
      string(REPLACE ";" ", " _may "${_allowed_${_folder}}")
      string(APPEND _errors "  core/${_f}: ${_inc} (core/${_folder}/ may include only: ${_may})\n")
    endif()
  endforeach()
endforeach()
if(_errors)
  message(FATAL_ERROR "core layering: includes against the direction of core/Layering.cmake:\n${_errors}")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
