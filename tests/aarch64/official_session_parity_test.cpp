// The official checkpoints (exported at test time from ../shared/official,
// nothing of them kept in the repository) on the project's demo session,
// retargeted by the aarch64 build (under the emulator) and by the host's
// x86-64 build: the two must agree over the whole session.
#include "session_parity.hpp"

extern const char* const deixis_required_shared_path;
const char* const deixis_required_shared_path = "official/ismar2023-right.pt";

namespace {

using deixis::aarch64_testing::build_path;
using deixis::aarch64_testing::check_session_agrees;
using deixis::aarch64_testing::log_text;
using deixis::aarch64_testing::run_program;

const std::string kDemo = std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv";

// weights/export.py, run by the host's Python, writes the binary weights.
std::string export_official(const std::string& model, const std::string& hand) {
  const std::string out = build_path("aarch64-" + model + ".bin");
  const std::string log = build_path("aarch64-" + model + ".export.log");
  const int status = run_program({DEIXIS_PYTHON, std::string(DEIXIS_SOURCE_DIR) + "/weights/export.py",
                                  std::string(DEIXIS_SHARED_DIR) + "/official/" + model + ".pt", "--handedness",
                                  hand, "--bin", out},
                                 log);
  INFO(log_text(log));
  REQUIRE(status == 0);
  return out;
}

}  // namespace

TEST_CASE("official right-handed checkpoint, demo session", "[aarch64][session][official]") {
  const std::string weights = export_official("ismar2023-right", "right");
  check_session_agrees("official-right", kDemo,
                       {"--weights", weights, "--user-height", "1.61", "--avatar-root", "2,0,-1,90"});
}

TEST_CASE("official left-handed checkpoint, demo session mirrored to a left-handed user",
          "[aarch64][session][official]") {
  const std::string weights = export_official("ismar2023-left", "left");
  check_session_agrees("official-left", kDemo, {"--weights", weights, "--handedness", "left"});
}
