// Writes a seeded random model for the install test's consumer.
#include <cstdio>

#include "support/random_model.hpp"
#include "weights/load.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const deixis::Status saved = deixis::weights::save_binary_weights(*deixis::testing::random_model(7), argv[1]);
  if (!saved) {
    std::fprintf(stderr, "%s\n", saved.message().c_str());
    return 1;
  }
  return 0;
}
