# The C API's real clients: C99 programs and a C# (Mono) console test, all
# against libdeixis.so (capi/), compared with `deixis retarget`.
if(NOT TARGET deixis_shared)
  return()
endif()

enable_language(C)

set(capi_session ${PROJECT_SOURCE_DIR}/examples/demo-session.csv)
function(deixis_c99_program name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic)
  target_link_libraries(${name} PRIVATE deixis_shared m)
  if(DEIXIS_SANITIZE)
    # Linked by the C++ driver so that the sanitizers' C++ parts (UBSan's
    # vptr checks inside libdeixis) are in the executable's runtime.
    set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
  endif()
endfunction()

deixis_c99_program(capi_c99_client c99_client.c csv_table.c)
deixis_c99_program(capi_c99_hostile c99_hostile.c csv_table.c)
target_link_libraries(capi_c99_hostile PRIVATE Threads::Threads)
deixis_c99_program(capi_c_layout c_layout.c)
deixis_c99_program(capi_readme_example_c readme_example.c)
# The README's C example as written: it runs and prints the avatar's fingertip, nothing else.
add_test(NAME capi_readme_example_c
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/expect_output.sh "avatar fingertip at " $<TARGET_FILE:capi_readme_example_c>)

# The C program and the CLI on the demo session: every value within
# 1e-6 + 2e-6 |value| (the CLI prints %.7g).
add_test(NAME capi_c99_equals_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_against_cli.sh $<TARGET_FILE:deixis> ${capi_session}
                 ${CMAKE_CURRENT_BINARY_DIR}/c99 $<TARGET_FILE:capi_c99_client>)
add_test(NAME capi_c99_hostile
         COMMAND capi_c99_hostile ${PROJECT_SOURCE_DIR}/weights/deixis-default.bin ${capi_session})
# The same with every avatar setting the CLI has away from its default.
add_test(NAME capi_c99_equals_cli_settings
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_against_cli.sh $<TARGET_FILE:deixis> ${capi_session}
                 ${CMAKE_CURRENT_BINARY_DIR}/c99-settings $<TARGET_FILE:capi_c99_client>
                 --user-height 1.61 --avatar-height 1.79 --user-root 0.1,1.55,-0.2,10 --avatar-root 2,0.2,-1,90
                 --handedness left --ik fabrik --mode pointing)
set_tests_properties(capi_c99_equals_cli capi_c99_equals_cli_settings capi_c99_hostile PROPERTIES TIMEOUT 120)

# C#: Runtime/Deixis.cs of the Unity package and a console Main, built with
# Mono's mcs and run with mono at test time (skipped, 77, without them).
# Under the sanitizers mono gets Clang's ASan runtime preloaded.
set(capi_asan_runtime "")
if(DEIXIS_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                  OUTPUT_VARIABLE capi_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
add_test(NAME capi_csharp_mono
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/csharp/run_csharp_test.sh
                 $<TARGET_FILE:deixis> ${capi_session} ${CMAKE_CURRENT_BINARY_DIR}/csharp
                 ${PROJECT_SOURCE_DIR}/capi/unity/Runtime/Deixis.cs ${CMAKE_CURRENT_SOURCE_DIR}/csharp/DeixisTest.cs
                 $<TARGET_FILE:capi_c_layout> $<TARGET_FILE_DIR:deixis_shared> "${DEIXIS_SANITIZE}"
                 "${capi_asan_runtime}")
set_tests_properties(capi_csharp_mono PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
