# One GoogleTest executable per test file (tests/<layer>/<name>.cpp -> riser_test_<layer>_<name>),
# so a layer's tests build and run independently. Labels: the layer name; test_*_full.cpp also `slow`;
# the in-process tests below also `unit`: what a developer runs while editing (`ctest -L unit`, about
# 30 s on 2 cores). The default suite (`ctest -LE slow`) is unchanged by it.
set(RISER_UNIT_TESTS
  core/test_collision core/test_forces core/test_integrators core/test_rng core/test_weighting
  core/test_scene_validation core/test_gas_simple core/test_single_particle core/test_pruning
  core/test_thread_pool core/test_layering core/test_architecture_doc ensemble/plan layout/test_study_index)
file(GLOB_RECURSE _test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
foreach(_src ${_test_sources})
  get_filename_component(_name ${_src} NAME_WE)
  get_filename_component(_dir ${_src} DIRECTORY)
  get_filename_component(_layer ${_dir} NAME)
  if(_name MATCHES "^support_")
    continue()
  endif()
  set(_target riser_test_${_layer}_${_name})
  file(GLOB _support CONFIGURE_DEPENDS ${_dir}/support_*.cpp)
  add_executable(${_target} ${_src} ${_support})
  if(_layer STREQUAL "core")
    target_link_libraries(${_target} PRIVATE riser_core GTest::gtest_main)
  elseif(_layer STREQUAL "layout")
    target_link_libraries(${_target} PRIVATE riser_layout GTest::gtest_main)
  elseif(_layer STREQUAL "ensemble")
    target_link_libraries(${_target} PRIVATE riser_ensemble GTest::gtest_main)
  elseif(_layer STREQUAL "analysis")
    target_link_libraries(${_target} PRIVATE riser_analysis GTest::gtest_main)
  elseif(_layer STREQUAL "adaptive")
    target_link_libraries(${_target} PRIVATE riser_adaptive GTest::gtest_main)
  else()
    target_link_libraries(${_target} PRIVATE riser_core riser_ensemble riser_analysis GTest::gtest_main)
  endif()
  target_compile_definitions(${_target} PRIVATE
    RISER_BIN="$<TARGET_FILE:riser>" RISER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(_target STREQUAL "riser_test_core_test_layering")
    target_compile_definitions(${_target} PRIVATE RISER_CMAKE="${CMAKE_COMMAND}")  # runs core/Layering.cmake
  endif()
  if(_name MATCHES "^test_.*_full$")
    # Slow sets (e.g. the >= 400-replicate calibration): one ctest test per executable, labels
    # <layer> and `slow`; the default suite runs `ctest -LE slow` (Makefile.studies test / test-slow).
    add_test(NAME ${_target} COMMAND ${_target})
    set_tests_properties(${_target} PROPERTIES LABELS "${_layer};slow" TIMEOUT 3600)
  else()
    gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${_layer} TIMEOUT 600)
    if("${_layer}/${_name}" IN_LIST RISER_UNIT_TESTS)
      # The discovered tests' names are known only when ctest reads the discovery's list (the
      # variable <target>_TESTS): a script read after it adds the label.
      set(_unit_script ${CMAKE_CURRENT_BINARY_DIR}/${_target}_unit.cmake)
      file(WRITE ${_unit_script}
           "foreach(_t IN LISTS ${_target}_TESTS)\n"
           "  set_tests_properties(\"\${_t}\" PROPERTIES LABELS \"${_layer};unit\")\n"
           "endforeach()\n")
      set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_unit_script})
    endif()
  endif()
endforeach()
