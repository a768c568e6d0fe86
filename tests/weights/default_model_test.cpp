// The built-in default: it loads, and it is the shipped weights file.
#include <catch2/catch.hpp>

#include <cstring>

#include "weights/default_model.hpp"
#include "weights/load.hpp"

using namespace deixis;
using namespace deixis::weights;

TEST_CASE("the built-in default model loads and equals weights/deixis-default.{bin,json}", "[weights]") {
  REQUIRE(has_default_model());
  const LoadResult embedded = load_default_model();
  INFO(embedded.error);
  REQUIRE(embedded);
  for (const char* file : {"/weights/deixis-default.bin", "/weights/deixis-default.json"}) {
    const LoadResult shipped = load_weights_file(std::string(DEIXIS_SOURCE_DIR) + file);
    INFO(file << ": " << shipped.error);
    REQUIRE(shipped);
    CHECK(shipped.model->trained_hand == embedded.model->trained_hand);
    ModelWeights a = *embedded.model, b = *shipped.model;
    const auto va = tensor_views(a), vb = tensor_views(b);
    int differing = 0;
    for (std::size_t t = 0; t < va.size(); ++t)
      for (int k = 0; k < va[t].size(); ++k) differing += std::memcmp(&va[t].at(k), &vb[t].at(k), sizeof(float)) != 0;
    CHECK(differing == 0);
  }
}
