# Study specs -> realizations -> execution (local pool, make, MPI). Knows nothing of statistics.
file(GLOB_RECURSE RISER_ENSEMBLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_ensemble STATIC ${RISER_ENSEMBLE_SOURCES})
target_link_libraries(riser_ensemble PUBLIC riser_core)
if(MPI_CXX_FOUND)
  target_link_libraries(riser_ensemble PUBLIC MPI::MPI_CXX)
  target_compile_definitions(riser_ensemble PUBLIC RISER_HAVE_MPI=1)
endif()
