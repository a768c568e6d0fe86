// Writes a seeded random model for the install test's consumer.
#include <cstdio>

#include "support/random_model.hpp"
#include "weights/load.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  std::string error;
  if (!deixis::weights::save_binary_weights(*deixis::testing::random_model(7), argv[1], error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  return 0;
}
