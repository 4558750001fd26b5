# Study specs -> realizations -> execution (local pool, make, MPI). Knows nothing of statistics.
file(GLOB_RECURSE RISER_ENSEMBLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(riser_ensemble STATIC ${RISER_ENSEMBLE_SOURCES})
target_link_libraries(riser_ensemble PUBLIC riser_core riser_layout)
if(MPI_CXX_FOUND)
  target_link_libraries(riser_ensemble PUBLIC MPI::MPI_CXX)
  target_compile_definitions(riser_ensemble PUBLIC RISER_HAVE_MPI=1)
endif()
# The committed study-spec schema, compiled in for `riser study schema study`.
set(_study_schema ${PROJECT_SOURCE_DIR}/schema/study.schema.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_study_schema})
file(READ ${_study_schema} RISER_STUDY_SCHEMA)
configure_file(StudySchema.inc.in ${CMAKE_CURRENT_BINARY_DIR}/StudySchema.inc @ONLY)
target_include_directories(riser_ensemble PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
