# Benchmarks are not part of the default test suite. See docs/PERFORMANCE.md and docs/ACCURACY.md.
file(GLOB _micro CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro_*.cpp)
if(benchmark_FOUND AND _micro)
  add_executable(riser_micro_bench ${_micro})
  target_link_libraries(riser_micro_bench PRIVATE riser_core benchmark::benchmark)
endif()

# DSMC work-precision (docs/ACCURACY.md): Haff cooling and equilibrium collision rate vs particles
# per cell and dt vs CPU time, Nanbu and NTC. Not in the default suite; writes into docs/.
add_executable(riser_bench_work_precision_dsmc ${CMAKE_CURRENT_SOURCE_DIR}/work_precision_dsmc.cpp)
target_link_libraries(riser_bench_work_precision_dsmc PRIVATE riser_core)

# Particle-integrator work-precision (docs/ACCURACY.md §4b): euler, semi_implicit, rk2, exponential
# and cvode (rtol ladder) vs a CVODE 1e-12 reference over a dt ladder, error vs CPU time, through the
# step loop. Not in the default suite; writes into docs/.
add_executable(riser_bench_work_precision_integrators ${CMAKE_CURRENT_SOURCE_DIR}/work_precision_integrators.cpp)
target_link_libraries(riser_bench_work_precision_integrators PRIVATE riser_core)

# Adaptive threshold design vs a fixed grid on the synthetic riser (docs/ADAPTIVE.md, "Benchmark"):
# core-hours, final width and coverage over many replicates. Not in the default suite.
add_executable(riser_bench_adaptive ${CMAKE_CURRENT_SOURCE_DIR}/adaptive_design.cpp)
target_link_libraries(riser_bench_adaptive PRIVATE riser_adaptive)
