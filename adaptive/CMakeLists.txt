# Sequential threshold designs: above ensemble (runs realizations) and analysis (reads their files
# and estimates U_c); neither of those knows this layer (docs/ADAPTIVE.md).
file(GLOB_RECURSE RISER_ADAPTIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_adaptive STATIC ${RISER_ADAPTIVE_SOURCES})
target_link_libraries(riser_adaptive PUBLIC riser_ensemble riser_analysis)
