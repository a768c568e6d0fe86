// Catch2 main for the tests that need nothing beside the clone.
#include "catch_run.hpp"

int main(int argc, char** argv) { return deixis_catch_run(argc, argv); }
