// Equality with the official model: export the official checkpoints with
// weights/export.py at test time, load both formats, and reproduce the
// official PyTorch outputs of every reference window.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/model.hpp"
#include "weights/load.hpp"

extern const char* const deixis_required_shared_path;
const char* const deixis_required_shared_path = "official/ismar2023-right.pt";

namespace {

std::string official(const std::string& file) { return std::string(DEIXIS_SHARED_DIR) + "/official/" + file; }

// Runs the exporter into the build tree; returns the two paths written.
std::pair<std::string, std::string> export_checkpoint(const std::string& model, const std::string& hand) {
  const std::string out = std::string(DEIXIS_BINARY_DIR) + "/tests/exported-" + model;
  const std::string cmd = std::string("\"") + DEIXIS_PYTHON + "\" \"" + DEIXIS_SOURCE_DIR + "/weights/export.py\" \"" +
                          official(model + ".pt") + "\" --handedness " + hand + " --json \"" + out +
                          ".json\" --bin \"" + out + ".bin\"";
  INFO(cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  return {out + ".json", out + ".bin"};
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

deixis::InputWindow window_from(const nlohmann::json& rows) {
  deixis::InputWindow w;
  REQUIRE(rows.size() == static_cast<std::size_t>(deixis::kWindowFrames));
  for (int t = 0; t < deixis::kWindowFrames; ++t) {
    REQUIRE(rows[static_cast<std::size_t>(t)].size() == static_cast<std::size_t>(deixis::kInputRowSize));
    for (int k = 0; k < deixis::kInputRowSize; ++k)
      w(k, t) = rows[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)].get<float>();
  }
  return w;
}

void check_model(const std::string& model, const std::string& hand) {
  const auto [json_path, bin_path] = export_checkpoint(model, hand);
  const auto from_json = deixis::weights::load_weights_file(json_path);
  const auto from_bin = deixis::weights::load_weights_file(bin_path);
  INFO(from_json.error << from_bin.error);
  REQUIRE(from_json);
  REQUIRE(from_bin);
  CHECK(from_bin.model->trained_hand == (hand == "right" ? deixis::Hand::right : deixis::Hand::left));
  // The C++ writer and the Python exporter produce the same bytes.
  std::vector<unsigned char> exported;
  REQUIRE(deixis::read_file(bin_path, exported));
  CHECK(deixis::weights::binary_weights_image(*from_json.model) == exported);

  const auto reference = read_json(official(model + ".reference.json"));
  const auto& cases = reference.at("cases");
  REQUIRE(cases.size() == 48);
  deixis::ForwardScratch scratch;
  double worst = 0.0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto user = window_from(cases[c].at("local"));
    const auto avatar = window_from(cases[c].at("remote"));
    deixis::NetworkOutput y_json, y_bin;
    deixis::forward_window(*from_json.model, user, avatar, y_json, scratch);
    deixis::forward_window(*from_bin.model, user, avatar, y_bin, scratch);
    const auto& expected = cases[c].at("output");
    REQUIRE(expected.size() == 21);
    for (int k = 0; k < deixis::kOutputs; ++k) {
      const double e = expected[static_cast<std::size_t>(k)].get<double>();
      const double err = std::abs(static_cast<double>(y_bin(k)) - e);
      worst = std::max(worst, err);
      INFO(model << " case " << c << " output " << k << ": got " << y_bin(k) << ", official " << e);
      CHECK(err <= 1e-5);
    }
    // The two formats hold the same floats, so the same arithmetic.
    CHECK((y_json.array() == y_bin.array()).all());
  }
  WARN(model << ": maximum absolute error over 48 windows x 21 outputs = " << worst);
}

}  // namespace

TEST_CASE("official right-handed checkpoint reproduced through both formats", "[parity]") {
  check_model("ismar2023-right", "right");
}

TEST_CASE("official left-handed checkpoint reproduced through both formats", "[parity]") {
  check_model("ismar2023-left", "left");
}
