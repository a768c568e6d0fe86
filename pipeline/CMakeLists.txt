# deixis::pipeline: the Avatar (pipeline/avatar.hpp), compiled once here
# (the engine's and IK's templates live in avatar.cpp). Static and
# position-independent, so that libdeixis.so (capi/) can take it in whole.
add_library(deixis_pipeline STATIC avatar.cpp)
add_library(deixis::pipeline ALIAS deixis_pipeline)
set_target_properties(deixis_pipeline PROPERTIES EXPORT_NAME pipeline POSITION_INDEPENDENT_CODE ON
                      OUTPUT_NAME deixis_pipeline)
target_include_directories(deixis_pipeline PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/deixis>)
target_compile_features(deixis_pipeline PUBLIC cxx_std_17)
target_link_libraries(deixis_pipeline PUBLIC Eigen3::Eigen deixis::io
                      PRIVATE deixis::engine deixis::ik deixis::weights $<BUILD_INTERFACE:deixis_warnings>)
install(TARGETS deixis_pipeline EXPORT deixisTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/deixis/pipeline
        FILES_MATCHING PATTERN "*.hpp" PATTERN "avatar.cpp")
