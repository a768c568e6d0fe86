# deixis_header_module(NAME dir DEPS ...): an INTERFACE target over the headers of
# one top-level folder. In the tree, include as "dir/x.hpp"; installed, as
# <deixis/dir/x.hpp> (or "dir/x.hpp": both include roots are exported).
function(deixis_header_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  add_library(deixis_${name} INTERFACE)
  add_library(deixis::${name} ALIAS deixis_${name})
  set_target_properties(deixis_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(deixis_${name} INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/deixis>)
  target_compile_features(deixis_${name} INTERFACE cxx_std_17)
  target_link_libraries(deixis_${name} INTERFACE ${M_DEPS})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/deixis/${name}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()
