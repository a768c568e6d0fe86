// The official model's own outputs (../shared/official/*.reference.json, read at
// run time) as IK targets: with the default skeleton and the hand-frame
// convention of ik/README.md, the fingertip and the head and hand rotations are
// met and the wrist stays on the network's hand position for most outputs (the
// rest ask for more wrist bend than the default limits allow). Every other
// hand-frame axis convention leaves the median wrist 4 to 30 cm off. Skipped
// (exit 77) when the reference files are absent.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ik/default_skeleton.hpp"
#include "ik/effectors.hpp"
#include "ik/solver.hpp"

using namespace deixis;
using namespace deixis::ik;

namespace {

std::vector<std::vector<float>> reference_outputs(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::printf("skipped: %s not found (official reference outputs are read at run time only)\n", path.c_str());
    std::exit(77);
  }
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<std::vector<float>> out;
  for (const auto& c : j.at("cases")) {
    std::vector<float> y;
    for (const auto& v : c.at("output")) {
      if (v.is_array())
        for (const auto& w : v) y.push_back(w.get<float>());
      else
        y.push_back(v.get<float>());
    }
    REQUIRE(y.size() == 21);
    out.push_back(y);
  }
  return out;
}

}  // namespace

TEST_CASE("official model outputs are met by the default skeleton", "[ik][official]") {
  const Hand side = GENERATE(Hand::right, Hand::left);
  const std::string file = side == Hand::right ? "ismar2023-right.reference.json" : "ismar2023-left.reference.json";
  const std::vector<std::vector<float>> outputs = reference_outputs(std::string(DEIXIS_SHARED_DIR) + "/official/" + file);
  REQUIRE(!outputs.empty());
  const Skeleton s = default_skeleton(1.70f, side);
  const Algorithm alg = GENERATE(Algorithm::fabrik, Algorithm::ccd);
  float worst_tip = 0.0f, worst_wrist = 0.0f, worst_rot = 0.0f;
  std::vector<float> wrist;
  int met = 0;
  for (const std::vector<float>& y : outputs) {
    IkJob job;
    REQUIRE(decode_end_effectors(y.data(), job.effectors) == DecodeStatus::ok);
    SkeletonPose pose;
    IkResidual r;
    job.skeleton = &s;
    job.settings.algorithm = alg;
    job.settings.deterministic = true;
    job.output = &pose;
    job.residual = &r;
    REQUIRE(job.Run());
    worst_tip = std::max(worst_tip, r.tip_m);
    wrist.push_back(r.hand_position_m);
    met += r.tip_m <= 1e-3f && r.hand_rotation_rad <= deg_to_rad(1.0f) && r.head_rotation_rad <= deg_to_rad(1.0f) ? 1 : 0;
    worst_wrist = std::max(worst_wrist, r.hand_position_m);
    worst_rot = std::max({worst_rot, r.hand_rotation_rad, r.head_rotation_rad});
  }
  std::sort(wrist.begin(), wrist.end());
  const float median_wrist = wrist[wrist.size() / 2];
  std::printf("%s, %s: %d of %zu outputs within 1 mm / 1 deg; wrist off the hand target: median %.2f mm, worst %.1f mm; "
              "worst fingertip %.1f mm, rotation %.1f deg\n",
              file.c_str(), alg == Algorithm::fabrik ? "FABRIK" : "CCD", met, outputs.size(), median_wrist * 1000.0f,
              worst_wrist * 1000.0f, worst_tip * 1000.0f, rad_to_deg(worst_rot));
  CHECK(median_wrist < 0.005f);
  CHECK(met >= static_cast<int>(outputs.size()) * 3 / 4);
  CHECK(std::isfinite(worst_tip));
}
