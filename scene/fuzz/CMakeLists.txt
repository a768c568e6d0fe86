# libFuzzer target for the room description parser (clang, DEIXIS_FUZZ=ON).
# The short ctest run is registered in tests/scene/CMakeLists.txt.
deixis_add_fuzzer(fuzz_room_parser fuzz_room_parser.cpp deixis::scene)
