# libFuzzer target for the room description parser (clang, DEIXIS_FUZZ=ON).
# The short ctest run is registered in tests/scene/CMakeLists.txt.
add_executable(fuzz_room_parser fuzz_room_parser.cpp)
target_compile_options(fuzz_room_parser PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
target_link_options(fuzz_room_parser PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_libraries(fuzz_room_parser PRIVATE deixis::scene deixis_warnings)
