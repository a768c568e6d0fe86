# The C API (deixis.h): libdeixis.so with the built-in model inside and only
# the deixis_* functions exported, and a self-contained libdeixis.a.

add_library(deixis_shared SHARED deixis_c.cpp)
target_link_libraries(deixis_shared PRIVATE deixis::pipeline deixis::engine deixis::ik deixis::weights
                      $<BUILD_INTERFACE:deixis_warnings>)
# Symbols of the static pipeline stay inside the library.
target_link_options(deixis_shared PRIVATE "LINKER:--exclude-libs,ALL")
if(NOT DEIXIS_SANITIZE)  # under the sanitizers their runtime comes with the executable (or LD_PRELOAD)
  target_link_options(deixis_shared PRIVATE "LINKER:--no-undefined")
endif()

# The pipeline's objects go in whole: avatar.cpp is the heaviest unit of the
# project to compile (about a minute), so it is compiled once, in
# deixis_pipeline (same flags: position-independent, hidden symbols).
add_library(deixis_static STATIC deixis_c.cpp $<TARGET_OBJECTS:deixis_pipeline>)
target_link_libraries(deixis_static PRIVATE deixis::engine deixis::ik deixis::weights deixis::io
                      $<BUILD_INTERFACE:deixis_warnings>)

foreach(t deixis_shared deixis_static)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME deixis CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
set_target_properties(deixis_shared PROPERTIES EXPORT_NAME c VERSION ${PROJECT_VERSION} SOVERSION 1)
set_target_properties(deixis_static PROPERTIES EXPORT_NAME c_static)
add_library(deixis::c ALIAS deixis_shared)
add_library(deixis::c_static ALIAS deixis_static)
# The pipeline library is compiled with hidden symbols too, for the shared library.
set_target_properties(deixis_pipeline PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

install(TARGETS deixis_shared deixis_static EXPORT deixisTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES deixis.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_file(deixis.pc.in ${CMAKE_CURRENT_BINARY_DIR}/deixis.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deixis.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
