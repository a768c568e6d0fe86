// The weight formats: round trips, and every way a file can be wrong.
#include <algorithm>
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "support/random_model.hpp"
#include "weights/binary_format.hpp"
#include "weights/json_format.hpp"
#include "weights/load.hpp"

using namespace deixis;
using namespace deixis::weights;

namespace {

bool same_tensors(const ModelWeights& a, const ModelWeights& b) {
  ModelWeights ca = a, cb = b;
  const auto va = tensor_views(ca), vb = tensor_views(cb);
  for (std::size_t t = 0; t < va.size(); ++t)
    for (int k = 0; k < va[t].size(); ++k)
      if (std::memcmp(&va[t].at(k), &vb[t].at(k), sizeof(float)) != 0) return false;
  return a.trained_hand == b.trained_hand;
}

// Re-seals a modified binary image with a correct CRC, so that the check
// under test is the one after the checksum.
void reseal(std::vector<unsigned char>& img) {
  const std::uint32_t crc = crc32(img.data(), img.size() - 4);
  for (int k = 0; k < 4; ++k) img[img.size() - 4 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(crc >> (8 * k));
}

std::size_t find_bytes(const std::vector<unsigned char>& img, const std::string& s) {
  for (std::size_t k = 0; k + s.size() <= img.size(); ++k)
    if (std::memcmp(img.data() + k, s.data(), s.size()) == 0) return k;
  FAIL("not found: " << s);
  return 0;
}

LoadResult parse(const std::vector<unsigned char>& img) { return parse_binary_weights(img.data(), img.size(), "x.bin"); }

void expect_error(const LoadResult& r, const std::string& fragment) {
  INFO("error: " << r.error);
  CHECK_FALSE(r);
  CHECK(r.model == nullptr);
  CHECK(r.error.find(fragment) != std::string::npos);
}

std::string temp_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/tests/" + name; }

}  // namespace

TEST_CASE("binary and JSON formats round trip bit for bit", "[weights]") {
  const auto model = testing::random_model(41, Hand::left);
  const auto img = binary_weights_image(*model);
  CHECK(img.size() < 45u * 1024u);
  const LoadResult b = parse(img);
  REQUIRE(b);
  CHECK(same_tensors(*b.model, *model));
  const LoadResult j = parse_json_weights(json_weights_text(*model, "a test model"), "x.json");
  INFO(j.error);
  REQUIRE(j);
  CHECK(same_tensors(*j.model, *model));
  // Through files, detected by content.
  std::string error;
  REQUIRE(save_binary_weights(*model, temp_path("rt.weights")));
  REQUIRE(save_json_weights(*model, temp_path("rt.json.weights")));
  const LoadResult fb = load_weights_file(temp_path("rt.weights"));
  const LoadResult fj = load_weights_file(temp_path("rt.json.weights"));
  REQUIRE(fb);
  REQUIRE(fj);
  CHECK(same_tensors(*fb.model, *fj.model));
  CHECK(fb.model->trained_hand == Hand::left);
}

TEST_CASE("binary: magic, truncation, damage, version", "[weights]") {
  const auto img = binary_weights_image(*testing::random_model(42));
  auto bad = img;
  bad[0] = 'X';
  expect_error(parse(bad), "bad magic");
  // Every truncation is refused (sampled across the file, and at the ends).
  for (std::size_t n = 0; n < img.size(); n += (n < 64 || n > img.size() - 64) ? 1 : 97) {
    const LoadResult r = parse_binary_weights(img.data(), n, "x.bin");
    INFO("truncated to " << n << ": " << r.error);
    CHECK_FALSE(r);
  }
  // Single flipped bits are caught by the checksum.
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    bad = img;
    const std::size_t at = 12 + rng() % (img.size() - 12);
    bad[at] ^= static_cast<unsigned char>(1u << (rng() % 8));
    CHECK_FALSE(parse(bad));
  }
  bad = img;
  bad[8] = 2;  // version 2
  reseal(bad);
  expect_error(parse(bad), "format version 2");
  bad = img;
  bad[16] = 7;  // experts = 7
  reseal(bad);
  expect_error(parse(bad), "architecture experts = 7");
  bad = img;
  bad.insert(bad.end() - 4, 3, 0);
  reseal(bad);
  expect_error(parse(bad), "unexpected bytes");
}

TEST_CASE("binary: names, shapes and values are checked after the checksum", "[weights]") {
  const auto img = binary_weights_image(*testing::random_model(43));
  auto bad = img;
  bad[find_bytes(bad, "angle_encoder.w_l1")] = 'X';
  reseal(bad);
  expect_error(parse(bad), "unknown tensor 'Xngle_encoder.w_l1'");
  bad = img;
  // Rename a tensor onto another's name: a duplicate and, so, a missing one.
  const std::size_t at = find_bytes(bad, "gru.bias_hh_l1");
  bad[at + 13] = '0';
  reseal(bad);
  expect_error(parse(bad), "appears twice");
  bad = img;
  // A NaN in the data of the first tensor (after name, rank and two dims).
  const std::size_t data = find_bytes(bad, "gating_network.gru.weight_ih_l0") + 31 + 1 + 8;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bad[data + 4], &nan, 4);
  reseal(bad);
  expect_error(parse(bad), "'gating_network.gru.weight_ih_l0' value 1 is not finite");
  bad = img;
  const std::size_t dim = find_bytes(bad, "gating_network.gru.weight_ih_l0") + 31 + 1;
  bad[dim] = 17;  // [17, 3]: wrong shape and fewer values
  reseal(bad);
  CHECK_FALSE(parse(bad));
}

TEST_CASE("tensor set: missing, unknown, wrong shape, negative variance, parameter count", "[weights]") {
  const auto model = testing::random_model(44);
  const std::string text = json_weights_text(*model);
  auto doc = nlohmann::json::parse(text);
  const auto with = [&](auto edit) {
    auto d = doc;
    edit(d);
    return parse_json_weights(d.dump(), "m.json");
  };
  expect_error(with([](auto& d) { d["tensors"].erase(5); }), "is missing");
  expect_error(with([](auto& d) {
                 auto extra = d["tensors"][0];
                 extra["name"] = "encoder.extra";
                 d["tensors"].push_back(extra);
               }),
               "unknown tensor 'encoder.extra'");
  expect_error(with([](auto& d) { d["tensors"][0]["shape"] = {3, 18}; }), "has shape [3, 18], expected [18, 3]");
  expect_error(with([](auto& d) { d["tensors"][0]["data"].erase(0); }), "has 53 values");
  expect_error(with([](auto& d) {
                 for (auto& t : d["tensors"])
                   if (t["name"] == "motion_decoder.bn.running_var") t["data"][3] = -1.0;
               }),
               "'motion_decoder.bn.running_var' has a negative value");
  expect_error(with([](auto& d) { d["tensors"][2]["data"][0] = 1e39; }), "data[0] = 1e+39 is out of range for a 32-bit float");
  expect_error(with([](auto& d) { d["tensors"][2]["data"][0] = "0.5"; }), "data[0] is not a number");
  expect_error(with([](auto& d) { d["format"] = "other"; }), "\"format\"");
  expect_error(with([](auto& d) { d["version"] = 9; }), "\"version\"");
  expect_error(with([](auto& d) { d["handedness"] = "both"; }), "\"handedness\"");
  expect_error(with([](auto& d) { d["architecture"]["latent"] = 32; }), "architecture.latent = 32");
  expect_error(with([](auto& d) { d["parameter_count"] = 42112; }), "parameter_count");
  expect_error(with([](auto& d) { d["extra"] = 1; }), "unknown key 'extra'");
  // Cut in half: the error is just past the last character left (the end of
  // input), counted here: the text's length depends on how the random floats
  // print, which differs between architectures in the last bits.
  const std::string cut = text.substr(0, text.size() / 2);
  const std::size_t last_newline = cut.rfind('\n');
  const auto line = 1 + std::count(cut.begin(), cut.end(), '\n');
  const std::size_t column = cut.size() - (last_newline == std::string::npos ? 0 : last_newline + 1) + 1;
  expect_error(parse_json_weights(cut, "m.json"), "m.json: line " + std::to_string(line) + ", column " +
                                                      std::to_string(column) + ": not valid JSON: syntax error");
  expect_error(parse_json_weights("[1, 2]", "m.json"), "not a JSON object");
}

TEST_CASE("files: missing, empty, foreign content; atomic saves", "[weights]") {
  expect_error(load_weights_file(temp_path("does-not-exist.bin")), "cannot open");
  {
    std::ofstream(temp_path("empty.bin")).flush();
    std::ofstream(temp_path("foreign.bin")) << "PK\x03\x04 not weights";
  }
  expect_error(load_weights_file(temp_path("empty.bin")), "neither a deixis JSON nor a deixis binary");
  expect_error(load_weights_file(temp_path("foreign.bin")), "foreign.bin: neither");
  const auto model = testing::random_model(45);
  const Status saved = save_binary_weights(*model, temp_path("no-such-dir/out.bin"));
  CHECK_FALSE(saved);
  CHECK(saved.message().find("no-such-dir") != std::string::npos);
}
