# Files -> metrics -> reports. Reads only HDF5 files written by core; statistics with GSL.
file(GLOB_RECURSE RISER_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_analysis STATIC ${RISER_ANALYSIS_SOURCES})
target_link_libraries(riser_analysis PUBLIC riser_core riser_layout GSL::gsl)
