# The deterministic-seeded simulator. Knows nothing of ensembles or statistics.
file(GLOB_RECURSE RISER_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_core STATIC ${RISER_CORE_SOURCES})
target_include_directories(riser_core PUBLIC ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(riser_core PUBLIC GSL::gsl ${HDF5_LIBRARIES} nlohmann_json::nlohmann_json Eigen3::Eigen SUNDIALS::cvode)
target_compile_definitions(riser_core PUBLIC RISER_VERSION="${PROJECT_VERSION}")

# The layering of core/ (core/Layering.cmake: which folder may include which), checked before
# riser_core compiles and again whenever a file of core/ changes: an include against the direction
# fails the build, naming the file and the include.
file(GLOB_RECURSE RISER_CORE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/layering.stamp
  COMMAND ${CMAKE_COMMAND} -DCORE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layering.stamp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/Layering.cmake
  DEPENDS ${RISER_CORE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/Layering.cmake
  COMMENT "Checking the layering of core/ (core/Layering.cmake)"
  VERBATIM)
add_custom_target(riser_core_layering DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/layering.stamp)
add_dependencies(riser_core riser_core_layering)
