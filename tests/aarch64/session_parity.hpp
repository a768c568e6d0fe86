#pragma once
// One session through two builds of `deixis retarget`: the host's (x86-64,
// run natively: the reference) and this cross build's (aarch64, run through
// the emulator). The avatar's effectors and the network's outputs must agree
// within 2e-4 on every frame (issue 17; 1e-4 until the features' dots were
// regrouped into lanes, which GCC contracts into fmas on aarch64 and not on
// x86-64: measured 1.10e-4 on the main job and 1.25e-4 with the official
// left checkpoint, the same with the AVX-512 gating's sum in softmax6's
// order: a last-bit difference carried by the autoregressive window, as
// between two x86-64 builds, cmake/README-aarch64.md).
//
// The solved skeleton (ik_ columns) is reported, not held to a bound: each
// warm-started solve stops anywhere within the solver's tolerance and may or
// may not take a fresh start, so a 1e-6 change of its targets can move it by
// millimetres (the same happens between the baseline x86-64 and x86-64-v3
// builds on one machine). The IK itself is tested on aarch64 by the ik_ suite.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "aarch64/cross_programs.hpp"  // generated: the two programs and the emulator
#include "io/file_io.hpp"

extern char** environ;

namespace deixis::aarch64_testing {

// Network outputs and effectors: positions in metres, quaternion and 6D
// components unitless.
constexpr double kEffectorTolerance = 2e-4;

/// A CSV file of numbers with a header row, as `deixis retarget` writes it.
struct NumberTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

inline Result<NumberTable> read_number_table(const std::string& path) {
  Result<NumberTable> r;
  std::string text;
  r.status = read_file(path, text);
  if (!r) return r;
  std::size_t line_start = 0;
  int line_no = 0;
  while (line_start < text.size()) {
    std::size_t line_end = text.find('\n', line_start);
    if (line_end == std::string::npos) line_end = text.size();
    const std::string line = text.substr(line_start, line_end - line_start);
    line_start = line_end + 1;
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::size_t cell_start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', cell_start);
      cells.push_back(line.substr(cell_start, comma == std::string::npos ? std::string::npos : comma - cell_start));
      if (comma == std::string::npos) break;
      cell_start = comma + 1;
    }
    if (r.value.header.empty()) {
      r.value.header = cells;
      continue;
    }
    if (cells.size() != r.value.header.size()) {
      r.status = Status::error(path + ":" + std::to_string(line_no) + ": " + std::to_string(cells.size()) +
                               " cells, the header has " + std::to_string(r.value.header.size()));
      return r;
    }
    std::vector<double> row;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      char* end = nullptr;
      const double v = std::strtod(cells[k].c_str(), &end);
      if (cells[k].empty() || *end != '\0' || !std::isfinite(v)) {
        r.status = Status::error(path + ":" + std::to_string(line_no) + ": column " + r.value.header[k] + ": '" +
                                 cells[k] + "' is not a finite number");
        return r;
      }
      row.push_back(v);
    }
    r.value.rows.push_back(std::move(row));
  }
  if (r.value.header.empty()) r.status = Status::error(path + ": empty");
  return r;
}

/// Runs argv[0] with argv (no shell), standard output and error to `log_path`;
/// the exit status, or -1 when it could not start or was killed.
inline int run_program(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int raw = 0;
  if (waitpid(pid, &raw, 0) != pid) return -1;
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

inline std::string build_path(const std::string& name) { return std::string(DEIXIS_BINARY_DIR) + "/tests/" + name; }

inline std::string log_text(const std::string& path) {
  std::string text;
  (void)read_file(path, text);
  return text;
}

/// The worst difference in one group of columns, and where.
struct Worst {
  double difference = 0.0;
  std::string column;
  int frame = -1;
};

/// Retargets `session` with `options` through both programs and checks that
/// the two outputs agree. `tag` names the files written under build/tests.
inline void check_session_agrees(const std::string& tag, const std::string& session,
                                 const std::vector<std::string>& options) {
  const std::string x86_csv = build_path("aarch64-" + tag + ".host.csv");
  const std::string arm_csv = build_path("aarch64-" + tag + ".target.csv");

  std::vector<std::string> host = {cross::kHostCli, "retarget"};
  std::vector<std::string> target(std::begin(cross::kEmulator), std::end(cross::kEmulator));
  target.insert(target.end(), {cross::kTargetCli, "retarget"});
  for (auto* argv : {&host, &target}) argv->insert(argv->end(), options.begin(), options.end());
  host.insert(host.end(), {"--out", x86_csv, session});
  target.insert(target.end(), {"--out", arm_csv, session});

  const std::string host_log = build_path("aarch64-" + tag + ".host.log");
  const std::string target_log = build_path("aarch64-" + tag + ".target.log");
  {
    const int status = run_program(host, host_log);
    INFO("host: " << log_text(host_log));
    REQUIRE(status == 0);
  }
  {
    const int status = run_program(target, target_log);
    INFO("target: " << log_text(target_log));
    REQUIRE(status == 0);
  }

  const auto input = read_number_table(session);
  const auto x86 = read_number_table(x86_csv);
  const auto arm = read_number_table(arm_csv);
  INFO(input.status.message() << x86.status.message() << arm.status.message());
  REQUIRE(input);
  REQUIRE(x86);
  REQUIRE(arm);
  REQUIRE(x86.value.header == arm.value.header);
  // Every input frame was retargeted by both.
  REQUIRE(!input.value.rows.empty());
  REQUIRE(x86.value.rows.size() == input.value.rows.size());
  REQUIRE(arm.value.rows.size() == input.value.rows.size());

  const auto& header = x86.value.header;
  Worst effectors, ik;
  int compared = 0;
  for (std::size_t f = 0; f < x86.value.rows.size(); ++f) {
    const std::vector<double>& a = x86.value.rows[f];
    const std::vector<double>& b = arm.value.rows[f];
    for (std::size_t k = 0; k < header.size(); ++k) {
      const std::string& name = header[k];
      if (name == "frame" || name == "time") {
        INFO(tag << ": frame " << f << " " << name);
        REQUIRE(a[k] == b[k]);
        continue;
      }
      double d = std::abs(a[k] - b[k]);
      // q and -q are one rotation: a quaternion's four columns (_qx _qy _qz
      // _qw, in that order) are compared as one, up to sign.
      const bool quaternion = name.size() > 3 && name.compare(name.size() - 3, 3, "_qx") == 0;
      if (quaternion) {
        REQUIRE(k + 3 < header.size());
        REQUIRE(header[k + 3] == name.substr(0, name.size() - 3) + "_qw");
        double same = 0.0, flipped = 0.0;
        for (std::size_t c = k; c < k + 4; ++c) {
          same = std::max(same, std::abs(a[c] - b[c]));
          flipped = std::max(flipped, std::abs(a[c] + b[c]));
        }
        d = std::min(same, flipped);
      }
      Worst& w = name.rfind("ik_", 0) == 0 ? ik : effectors;
      ++compared;
      if (d > w.difference) w = {d, quaternion ? name.substr(0, name.size() - 1) + "*" : name, int(f)};
      if (quaternion) k += 3;
    }
  }
  REQUIRE(compared > 0);
  WARN(tag << ": " << x86.value.rows.size() << " frames; effectors and network outputs differ by at most "
           << effectors.difference << " (" << effectors.column << ", frame " << effectors.frame
           << "); the solved skeleton (not held to a bound) by " << ik.difference << " m (" << ik.column
           << ", frame " << ik.frame << ")");
  CHECK(effectors.difference <= kEffectorTolerance);
}

}  // namespace deixis::aarch64_testing
