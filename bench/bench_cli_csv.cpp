// `deixis retarget`'s CSV, in and out, without the retargeting (bench/README.md,
// "CLI session CSV"): SessionReader over a 20,520-row session file (the demo
// session 36 times, times running on), the output rows' formatting (46
// shortest-round-trip cells, as the CLI writes them) through an OutputFile,
// and both per row. Items are rows: items_per_second is frames per second.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "cli/output_files.hpp"
#include "cli/session_csv.hpp"

namespace {

constexpr int kCopies = 36;

// The session file, written once per process (removed at exit).
const std::string& session_path() {
  static const std::string path = [] {
    std::ifstream in(DEIXIS_DEMO_SESSION);
    std::string header, line;
    std::getline(in, header);
    std::vector<std::string> rest;  // each row without frame and time
    while (std::getline(in, line)) rest.push_back(line.substr(line.find(',', line.find(',') + 1)));
    const std::string p = "/tmp/bench_cli_csv." + std::to_string(::getpid()) + ".csv";
    std::ofstream out(p);
    out << header << "\n";
    long r = 0;
    for (int c = 0; c < kCopies; ++c)
      for (const std::string& cells : rest) {
        char head[64];
        std::snprintf(head, sizeof head, "%ld,%.17g", r, double(r) / 30.0);
        out << head << cells << "\n";
        ++r;
      }
    std::atexit([] { std::remove(session_path().c_str()); });
    return p;
  }();
  return path;
}

long session_rows() { return 570L * kCopies; }

// One output row from a session row, as the CLI formats it (values stand in
// for the avatar's: the row's own numbers, 46 cells in all).
void format_row(std::string& line, const deixis::cli::SessionFrame& f) {
  char number[32];
  std::snprintf(number, sizeof number, "%ld", f.frame);
  line = number;
  deixis::cli::append_cell(line, f.time);
  const auto pose = [&](const Eigen::Vector3f& p, const Eigen::Quaternionf& q) {
    for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, p(k));
    for (int k = 0; k < 4; ++k) deixis::cli::append_cell(line, q.coeffs()(k));
  };
  pose(f.user.head_position, f.user.head_rotation);
  pose(f.user.hand_position, f.user.hand_rotation);
  for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, f.user.fingertip_position(k));
  for (int k = 0; k < 21; ++k) deixis::cli::append_cell(line, f.user.hand_position(k % 3) * float(k + 1));
  for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, f.user_target_world(k));
  for (int k = 0; k < 3; ++k) deixis::cli::append_cell(line, f.avatar_target_world(k));
  line += '\n';
}

void BM_SessionCsvRead(benchmark::State& state) {
  const std::string& path = session_path();
  for (auto _ : state) {
    deixis::cli::SessionReader reader;
    if (!reader.open(path)) state.SkipWithError("cannot open the session");
    deixis::cli::SessionFrame f;
    long rows = 0;
    while (reader.next(f)) ++rows;
    if (!reader.status() || rows != session_rows()) state.SkipWithError("the session did not read back");
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations() * session_rows());
}
BENCHMARK(BM_SessionCsvRead)->Unit(benchmark::kMillisecond);

void BM_OutputCsvWrite(benchmark::State& state) {
  std::vector<deixis::cli::SessionFrame> frames;
  std::string error;
  if (!deixis::cli::read_session_csv(session_path(), frames, error)) state.SkipWithError(error.c_str());
  const std::string out_path = session_path() + ".out";
  std::string line;
  for (auto _ : state) {
    deixis::cli::OutputFile out;
    if (!out.open(out_path)) state.SkipWithError("cannot open the output");
    for (const auto& f : frames) {
      format_row(line, f);
      out.write(line);
    }
    benchmark::DoNotOptimize(out.bytes());
    out.abandon();  // no fsync: the figure is formatting and writing, not the disk
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(frames.size()));
}
BENCHMARK(BM_OutputCsvWrite)->Unit(benchmark::kMillisecond);

void BM_CsvInAndOut(benchmark::State& state) {
  const std::string& path = session_path();
  const std::string out_path = path + ".out";
  std::string line;
  for (auto _ : state) {
    deixis::cli::SessionReader reader;
    deixis::cli::OutputFile out;
    if (!reader.open(path) || !out.open(out_path)) state.SkipWithError("cannot open the files");
    deixis::cli::SessionFrame f;
    while (reader.next(f)) {
      format_row(line, f);
      out.write(line);
    }
    if (!reader.status()) state.SkipWithError("the session did not read back");
    out.abandon();
  }
  state.SetItemsProcessed(state.iterations() * session_rows());
}
BENCHMARK(BM_CsvInAndOut)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
