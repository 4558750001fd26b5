# The study folder's shared formats (docs/STUDY_LAYOUT.md): what the ensemble writes and the
# analysis and the adaptive driver read, one type each with its one writer and reader.
file(GLOB_RECURSE RISER_LAYOUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_layout STATIC ${RISER_LAYOUT_SOURCES})
target_link_libraries(riser_layout PUBLIC riser_core)
