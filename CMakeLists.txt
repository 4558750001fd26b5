cmake_minimum_required(VERSION 3.25)
project(riser VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the simulator is only useful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# No -ffast-math: results must be bitwise reproducible and IEEE-exact in the invariant tests.
add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# errno from sqrt is never read; without it sqrt is a single instruction the compiler can hoist.
add_compile_options(-fno-math-errno)
# No fused multiply-add contraction: the hot loops that have an AVX2 clone (target_clones) must
# give the same bits as their baseline version, so a result does not depend on the processor.
add_compile_options(-ffp-contract=off)
# No code reads the floating-point exception flags, so the compiler may evaluate both sides of a
# select (sqrt, division): that is what lets the force laws' loops vectorise. Values are unchanged.
add_compile_options(-fno-trapping-math)

option(RISER_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RISER_BUILD_BENCH "Build Google Benchmark micro-benchmarks" ON)

find_package(SUNDIALS REQUIRED COMPONENTS cvode)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(MPI COMPONENTS CXX)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

add_subdirectory(core)
add_subdirectory(layout)
add_subdirectory(ensemble)
add_subdirectory(analysis)
add_subdirectory(adaptive)
add_subdirectory(app)

if(RISER_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(RISER_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()
if(RISER_FUZZ)
  add_subdirectory(fuzz)
endif()
