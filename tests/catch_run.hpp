#pragma once
// Runs the Catch2 session (the test cases linked into this program) with the
// command line; catch_impl.cpp holds it, so Catch2's implementation is
// compiled once for all the mains.
int deixis_catch_run(int argc, char** argv);
