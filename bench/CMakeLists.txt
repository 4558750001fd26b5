# Benchmarks are not part of the default test suite. See docs/PERFORMANCE.md and docs/ACCURACY.md.
file(GLOB _micro CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro_*.cpp)
if(benchmark_FOUND AND _micro)
  add_executable(riser_micro_bench ${_micro})
  target_link_libraries(riser_micro_bench PRIVATE riser_core benchmark::benchmark)
endif()
