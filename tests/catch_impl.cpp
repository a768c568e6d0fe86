// Catch2's implementation, compiled once for every test program: both mains
// (catch_main.cpp, shared_data_main.cpp) run the session through
// deixis_catch_run (catch_run.hpp).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "catch_run.hpp"

int deixis_catch_run(int argc, char** argv) { return Catch::Session().run(argc, argv); }
