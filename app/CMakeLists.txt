add_executable(riser riser.cpp study.cpp analyze.cpp bench.cpp extend.cpp)
target_link_libraries(riser PRIVATE riser_core riser_ensemble riser_analysis riser_adaptive CLI11::CLI11)
