// Writes a long `deixis retarget` session for the memory test and the
// whole-command measurements (bench/README.md): the demo session's acts
// (three pointings, two touches, 570 rows) over and over, at 30 fps, frame
// numbers and times running on. The file is generated, never committed.
//
//   make_long_session ROWS OUT.csv [T0]    T0: the first row's time (default 0;
//                                          e.g. 1.7e9 for Unix-epoch times)
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "support/demo_session_acts.hpp"
#include "support/session_csv_writer.hpp"

namespace {
template <typename T>
void cell(std::string& s, T v) {
  char buf[40];
  s += ',';
  s.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: make_long_session ROWS OUT.csv [T0]\n");
    return 2;
  }
  char* end = nullptr;
  const long long rows = std::strtoll(argv[1], &end, 10);
  const double t0 = argc == 4 ? std::strtod(argv[3], nullptr) : 0.0;
  if (*end != '\0' || rows < 1) {
    std::fprintf(stderr, "make_long_session: ROWS must be a positive whole number\n");
    return 2;
  }
  using namespace deixis::testing;
  deixis::RootFrame user;
  user.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  const std::vector<SyntheticFrame> cycle = synthetic_session(demo_session_acts(), user, deixis::RootFrame{}, 1.0f);
  std::FILE* out = std::fopen(argv[2], "wb");
  if (!out) {
    std::perror(argv[2]);
    return 1;
  }
  const std::vector<std::string> columns = session_columns();
  std::string line;
  for (std::size_t k = 0; k < columns.size(); ++k) line += (k ? "," : "") + columns[k];
  line += '\n';
  std::fputs(line.c_str(), out);
  // The cells after frame and time, once per row of the cycle.
  std::vector<std::string> rest(cycle.size());
  for (std::size_t i = 0; i < cycle.size(); ++i) {
    const auto v = session_values(cycle[i], 0);
    for (std::size_t k = 2; k < columns.size(); ++k) cell(rest[i], static_cast<float>(v.at(columns[k])));
    rest[i] += '\n';
  }
  for (long long r = 0; r < rows; ++r) {
    line = std::to_string(r);
    cell(line, t0 + static_cast<double>(r) / 30.0);
    line += rest[static_cast<std::size_t>(r) % cycle.size()];
    if (std::fwrite(line.data(), 1, line.size(), out) != line.size()) {
      std::perror(argv[2]);
      return 1;
    }
  }
  if (std::fclose(out) != 0) {
    std::perror(argv[2]);
    return 1;
  }
  return 0;
}
