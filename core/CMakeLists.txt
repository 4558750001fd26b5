# The deterministic-seeded simulator. Knows nothing of ensembles or statistics.
file(GLOB_RECURSE RISER_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_core STATIC ${RISER_CORE_SOURCES})
target_include_directories(riser_core PUBLIC ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(riser_core PUBLIC ${HDF5_LIBRARIES} nlohmann_json::nlohmann_json Eigen3::Eigen SUNDIALS::cvode)
target_compile_definitions(riser_core PUBLIC RISER_VERSION="${PROJECT_VERSION}")
