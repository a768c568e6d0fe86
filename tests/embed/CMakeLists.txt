# How an engine embeds deixis: the header-only engine and IK compiled with
# -fno-exceptions -fno-rtti, and the README's C++ snippet compiled as written
# (extracted from README.md at build time) against the Avatar pipeline.
# (Catch2 needs exceptions: these programs have their own main.)
add_executable(embed_header_only_engine header_only_engine.cpp)
target_compile_options(embed_header_only_engine PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(embed_header_only_engine PRIVATE deixis::engine deixis::ik deixis::weights deixis_warnings)
add_test(NAME embed_header_only_engine COMMAND embed_header_only_engine)

set(snippet ${CMAKE_CURRENT_BINARY_DIR}/readme_avatar_snippet.cpp)
add_custom_command(OUTPUT ${snippet}
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DNAME=avatar -DOUT=${snippet}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/extract_snippet.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/extract_snippet.cmake)
add_executable(embed_readme_snippet ${snippet})
target_compile_options(embed_readme_snippet PRIVATE -fno-exceptions -fno-rtti)
target_include_directories(embed_readme_snippet PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(embed_readme_snippet PRIVATE deixis::pipeline deixis_warnings)
add_test(NAME embed_readme_snippet COMMAND embed_readme_snippet)
set_tests_properties(embed_readme_snippet PROPERTIES PASS_REGULAR_EXPRESSION "fingertip [-0-9.]+ [-0-9.]+ [-0-9.]+")
