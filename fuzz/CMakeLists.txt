# libFuzzer targets for the scene and study-spec loaders (docs/HARDENING.md). Added by the
# top-level CMakeLists.txt only with -DRISER_FUZZ=ON, and only with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DRISER_FUZZ=ON -DRISER_BUILD_TESTS=OFF -DRISER_BUILD_BENCH=OFF
#   cmake --build build-fuzz --target fuzz_scene fuzz_spec
# The loaders' sources are compiled into each fuzzer directly (with -fsanitize=fuzzer,address,
# undefined), so nothing else of the project needs the instrumentation.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RISER_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
set(_scene_src ${PROJECT_SOURCE_DIR}/core/scene/Scene.cpp ${PROJECT_SOURCE_DIR}/core/util/TextFile.cpp)
set(_spec_src ${PROJECT_SOURCE_DIR}/ensemble/Spec.cpp ${PROJECT_SOURCE_DIR}/ensemble/SpecCheck.cpp
              ${PROJECT_SOURCE_DIR}/ensemble/SpecParse.cpp ${PROJECT_SOURCE_DIR}/ensemble/SpecAdaptive.cpp)

foreach(_t IN ITEMS fuzz_scene fuzz_spec)
  if(_t STREQUAL "fuzz_scene")
    add_executable(${_t} ${_t}.cpp ${_scene_src})
  else()
    add_executable(${_t} ${_t}.cpp ${_scene_src} ${_spec_src})
  endif()
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_t} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(${_t} PRIVATE RISER_VERSION="${PROJECT_VERSION}")
  target_compile_options(${_t} PRIVATE ${_fuzz_flags})
  target_link_options(${_t} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${_t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
