// Catch2 main for tests that need ../shared (official checkpoints, device
// captures). Where that material is absent, as in a user's own clone, the
// test says so and exits with 77, which ctest reports as skipped.
#include <cstdio>
#include <string>
#include <sys/stat.h>

#include "catch_run.hpp"

// Each test defines the file or folder under DEIXIS_SHARED_DIR it needs.
extern const char* const deixis_required_shared_path;

int main(int argc, char** argv) {
  const std::string path = std::string(DEIXIS_SHARED_DIR) + "/" + deixis_required_shared_path;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    std::printf("SKIPPED: %s is not here (reference material beside the clone); nothing to test against\n",
                path.c_str());
    return 77;
  }
  return deixis_catch_run(argc, argv);
}
