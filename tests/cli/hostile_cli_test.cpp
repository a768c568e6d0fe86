// `deixis retarget` against hostile input and hostile file systems (issue
// 15): every class of bad session CSV, outputs that are inputs or each
// other, directories, FIFOs, planted symlinks, standard output, failed runs
// beside earlier outputs. Each case asserts the exit status (2), the message,
// and that every file that existed before the run is unchanged (bytes, and
// mtime to the nanosecond), with no temporary left behind. Also: Unix-epoch
// times round-trip exactly, and memory does not grow with the session.
#include <catch2/catch.hpp>

#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/demo_session_acts.hpp"
#include "support/session_csv_writer.hpp"

using namespace deixis::testing;
namespace fs = std::filesystem;

namespace {

std::string scratch(const std::string& name) {
  const std::string dir = std::string(DEIXIS_BINARY_DIR) + "/tests/hostile-cli/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const std::string& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// What a file looks like from outside: kind, bytes (or link target), mtime, inode.
struct FileState {
  char kind = '?';
  std::string content;
  long long mtime_ns = 0;
  ino_t inode = 0;
  bool operator==(const FileState& o) const {
    return kind == o.kind && content == o.content && mtime_ns == o.mtime_ns && inode == o.inode;
  }
};

std::map<std::string, FileState> snapshot(const std::string& dir) {
  std::map<std::string, FileState> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    struct stat st {};
    const std::string p = e.path().string();
    REQUIRE(::lstat(p.c_str(), &st) == 0);
    FileState s;
    s.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
    s.inode = st.st_ino;
    if (S_ISLNK(st.st_mode)) {
      s.kind = 'l';
      s.content = fs::read_symlink(e.path()).string();
    } else if (S_ISREG(st.st_mode)) {
      s.kind = 'f';
      s.content = read_text(p);
    } else {
      s.kind = S_ISDIR(st.st_mode) ? 'd' : S_ISFIFO(st.st_mode) ? 'p' : 's';
    }
    files[e.path().filename().string()] = s;
  }
  return files;
}

struct Run {
  int status = -1;
  std::string err;
};

// Runs deixis through the shell, bounded by `timeout` (a hang shows as 124).
Run run_shell(const std::string& dir, const std::string& args, const std::string& redirect = "> /dev/null") {
  const std::string err_path = dir + "/../" + fs::path(dir).filename().string() + ".stderr";
  const std::string cmd = "cd \"" + dir + "\" && timeout 60 \"" + DEIXIS_CLI + "\" retarget " + args + " " + redirect +
                          " 2> \"" + err_path + "\"";
  const int raw = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.err = read_text(err_path);
  return r;
}

// A good session (the demo session's acts at 30 fps: all 570 rows, or the
// first `rows`, which keeps the sanitizer pass short) as cells, header first.
std::vector<std::vector<std::string>> session_cells(double t0 = 0.0, std::size_t rows_wanted = 570) {
  deixis::RootFrame user;
  user.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  const auto frames = synthetic_session(demo_session_acts(), user, deixis::RootFrame{}, 1.0f);
  std::vector<std::vector<std::string>> rows = {session_columns()};
  char buf[40];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto v = session_values(frames[i], long(i));
    std::vector<std::string> cells;
    for (const std::string& c : session_columns()) {
      if (c == "time") {
        std::snprintf(buf, sizeof buf, "%.17g", t0 + double(i) / 30.0);
      } else {
        std::snprintf(buf, sizeof buf, "%.9g", v.at(c));
      }
      cells.push_back(buf);
    }
    rows.push_back(cells);
    if (rows.size() > rows_wanted) break;
  }
  return rows;
}

constexpr std::size_t kShortRows = 90;

std::string csv_text(const std::vector<std::vector<std::string>>& rows) {
  std::string s;
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) s += (k ? "," : "") + r[k];
    s += "\n";
  }
  return s;
}

std::size_t column(const std::string& name) {
  const auto cols = session_columns();
  return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
}

// A directory with the good session `in.csv` and the outputs of a good run
// (out.csv, out.bvh), their mtimes set in the past so a rewrite would show.
std::string dir_with_earlier_outputs(const std::string& name) {
  const std::string dir = scratch(name);
  write_text(dir + "/in.csv", csv_text(session_cells(0.0, kShortRows)));
  const Run r = run_shell(dir, "--out out.csv --bvh out.bvh in.csv");
  REQUIRE(r.status == 0);
  for (const char* f : {"/in.csv", "/out.csv", "/out.bvh"}) {
    const timespec past[2] = {{1000000000, 123456789}, {1000000000, 123456789}};
    REQUIRE(::utimensat(AT_FDCWD, (dir + f).c_str(), past, 0) == 0);
  }
  return dir;
}

// Runs `args` in `dir` and checks: exit 2, `fragment` in the message,
// nothing in `dir` changed, no temporary left.
void expect_refused_unchanged(const std::string& dir, const std::string& args, const std::string& fragment,
                              const std::string& redirect = "> /dev/null") {
  const auto before = snapshot(dir);
  const Run r = run_shell(dir, args, redirect);
  INFO("deixis retarget " << args << "\nstderr: " << r.err);
  CHECK(r.status == 2);
  CHECK(r.err.find(fragment) != std::string::npos);
  const auto after = snapshot(dir);
  CHECK(after.size() == before.size());
  for (const auto& [name, state] : before) {
    INFO("file " << name);
    CHECK(after.count(name) == 1);
    if (after.count(name)) CHECK(after.at(name) == state);
  }
  for (const auto& [name, state] : after) CHECK(name.find(".partial") == std::string::npos);
}

}  // namespace

TEST_CASE("an output that is an input is refused, whatever name it goes by", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("same-as-input");
  REQUIRE(::symlink("in.csv", (dir + "/link.csv").c_str()) == 0);
  REQUIRE(::link((dir + "/in.csv").c_str(), (dir + "/hard.csv").c_str()) == 0);
  fs::create_directories(dir + "/sub");
  write_text(dir + "/w.bin", "not read: refused before loading");
  const std::string same = "is the same file as the session";
  expect_refused_unchanged(dir, "--out in.csv in.csv", same);
  expect_refused_unchanged(dir, "--out ./sub/../in.csv in.csv", same);
  expect_refused_unchanged(dir, "--out link.csv in.csv", same);
  expect_refused_unchanged(dir, "--out hard.csv in.csv", same);
  expect_refused_unchanged(dir, "--out out.csv --bvh in.csv in.csv", "--bvh in.csv is the same file as the session");
  expect_refused_unchanged(dir, "--out out.csv --html hard.csv in.csv", "--html hard.csv is the same file as the session");
  expect_refused_unchanged(dir, "--weights w.bin --out w.bin in.csv", "--out w.bin is the same file as --weights w.bin");
  // Standard output redirected onto the session (>> does not truncate it first).
  expect_refused_unchanged(dir, "in.csv", "--out (standard output) is the same file as the session", ">> in.csv");
  expect_refused_unchanged(dir, "- --out out.csv", "--out out.csv is the same file as the session -",
                           "< out.csv > /dev/null");
}

TEST_CASE("two outputs that are one file are refused", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("same-output");
  REQUIRE(::link((dir + "/out.csv").c_str(), (dir + "/out-hard.bvh").c_str()) == 0);
  const std::string own = "each output needs a file of its own";
  expect_refused_unchanged(dir, "--out out.csv --bvh out.csv in.csv", "--bvh out.csv is the same file as --out out.csv");
  expect_refused_unchanged(dir, "--out new.csv --bvh ./new.csv in.csv", own);  // neither exists yet
  expect_refused_unchanged(dir, "--out new.csv --bvh x.bvh --html x.bvh in.csv", own);
  expect_refused_unchanged(dir, "--out out.csv --bvh out-hard.bvh in.csv", own);
  // Standard output appended to (>> does not truncate) the file --bvh would replace.
  expect_refused_unchanged(dir, "--bvh out.bvh in.csv", "--bvh out.bvh is the same file as --out (standard output)",
                           ">> out.bvh");
  expect_refused_unchanged(dir, "--out out.csv --bvh - in.csv", "only --out can be standard output");
}

TEST_CASE("a failed run changes nothing an earlier run wrote", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("failed-run");
  // A bad row near the end: the temporaries have most of the session by then.
  auto rows = session_cells();
  rows[500][column("tip_py")] = "zz";
  write_text(dir + "/bad.csv", csv_text(rows));
  const timespec past[2] = {{1000000000, 5}, {1000000000, 5}};
  REQUIRE(::utimensat(AT_FDCWD, (dir + "/bad.csv").c_str(), past, 0) == 0);
  expect_refused_unchanged(dir, "--out out.csv --bvh out.bvh bad.csv", "bad.csv:501:18: column 'tip_py': 'zz' is not a number");
  expect_refused_unchanged(dir, "--out out.csv --bvh out.bvh --html out.html bad.csv", "bad.csv:501:18");
  // An output whose folder is missing is refused before anything is written.
  expect_refused_unchanged(dir, "--out out.csv --bvh missing/out.bvh in.csv", "missing/out.bvh: its folder missing");
}

TEST_CASE("a session larger than the HTML report takes is refused before any work", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("html-limit");
  REQUIRE(std::system(("\"" + std::string(DEIXIS_MAKE_LONG_SESSION) + "\" 45000 \"" + dir + "/long.csv\"").c_str()) == 0);
  expect_refused_unchanged(dir, "--out out.csv --bvh out.bvh --html out.html long.csv",
                           "--html: the session long.csv has 8");
  expect_refused_unchanged(dir, "--out out.csv --html out.html - < long.csv", "--html: the session - has 8");
}

TEST_CASE("an interrupted run removes its temporaries and leaves earlier outputs as they were", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("interrupted");
  const auto before = snapshot(dir);
  // The session comes through a pipe held open, so the run is mid-way for sure when the signal comes.
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(pipe_fds[0], 0);
    ::close(pipe_fds[1]);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    if (::chdir(dir.c_str()) != 0) ::_exit(100);
    ::execl(DEIXIS_CLI, DEIXIS_CLI, "retarget", "--out", "out.csv", "--bvh", "out.bvh", "-", static_cast<char*>(nullptr));
    ::_exit(101);
  }
  ::close(pipe_fds[0]);
  const std::string text = csv_text(session_cells());
  const std::size_t ten_rows = [&] {
    std::size_t at = 0;
    for (int k = 0; k < 11; ++k) at = text.find('\n', at) + 1;
    return at;
  }();
  REQUIRE(::write(pipe_fds[1], text.data(), ten_rows) == static_cast<ssize_t>(ten_rows));
  const auto temporaries = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().string().find(".partial") != std::string::npos;
    return n;
  };
  for (int k = 0; k < 2000 && temporaries() < 2; ++k) ::usleep(10000);
  CHECK(temporaries() == 2);  // out.csv's and out.bvh's, mid-way
  ::kill(pid, SIGTERM);
  int raw = 0;
  REQUIRE(::waitpid(pid, &raw, 0) == pid);
  ::close(pipe_fds[1]);
  CHECK(WIFSIGNALED(raw));
  CHECK((WIFSIGNALED(raw) && WTERMSIG(raw) == SIGTERM));
  CHECK(snapshot(dir) == before);
}

TEST_CASE("a closed standard output is a write error: exit 2, the reason, no file changed", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("closed-stdout");
  write_text(dir + "/in.csv", csv_text(session_cells()));  // 570 rows: 300 kB of output
  const auto before = snapshot(dir);
  // head exits after 100 bytes; the 300 kB of rows cannot fit the pipe after it.
  const std::string cmd = "cd \"" + dir + "\" && { \"" + DEIXIS_CLI +
                          "\" retarget --bvh out.bvh in.csv 2> ../closed-stdout.stderr; echo $? > ../closed-stdout.status; } "
                          "| head -c 100 > /dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string err = read_text(dir + "/../closed-stdout.stderr");
  INFO(err);
  CHECK(read_text(dir + "/../closed-stdout.status") == "2\n");
  CHECK(err.find("cannot write to standard output: Broken pipe") != std::string::npos);
  CHECK(snapshot(dir) == before);
}

TEST_CASE("a symlink planted at a temporary name is never followed", "[cli][hostile]") {
  const std::string dir = scratch("planted");
  write_text(dir + "/in.csv", csv_text(session_cells(0.0, kShortRows)));
  write_text(dir + "/victim.txt", "must stay\n");
  const std::string err_path = dir + "/../planted.stderr";
  // The child plants the symlinks at the names its own temporaries will try
  // first (FILE.<pid>-<n>.partial) and at FILE.partial, then becomes deixis.
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(100);
    for (const char* target : {"out.csv", "out.bvh"}) {
      ::symlink("victim.txt", (std::string(target) + ".partial").c_str());
      for (int n = 0; n < 4; ++n) {
        const std::string name = std::string(target) + "." + std::to_string(::getpid()) + "-" + std::to_string(n) + ".partial";
        ::symlink("victim.txt", name.c_str());
      }
    }
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err, 2);
    ::execl(DEIXIS_CLI, DEIXIS_CLI, "retarget", "--out", "out.csv", "--bvh", "out.bvh", "in.csv", static_cast<char*>(nullptr));
    ::_exit(101);
  }
  int raw = 0;
  REQUIRE(::waitpid(pid, &raw, 0) == pid);
  INFO(read_text(err_path));
  REQUIRE(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 0);
  CHECK(read_text(dir + "/victim.txt") == "must stay\n");
  CHECK(read_text(dir + "/out.csv").rfind("frame,time,", 0) == 0);
  CHECK(read_text(dir + "/out.bvh").rfind("HIERARCHY\n", 0) == 0);
  int links = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!fs::is_symlink(e.symlink_status())) continue;
    ++links;
    CHECK(fs::read_symlink(e.path()) == "victim.txt");  // left as planted
  }
  CHECK(links == 10);
}

TEST_CASE("directories and FIFOs are refused as input and as output, without waiting", "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("special");
  fs::create_directories(dir + "/folder");
  REQUIRE(::mkfifo((dir + "/fifo").c_str(), 0644) == 0);
  expect_refused_unchanged(dir, "--out x.csv folder", "folder: is a directory, not a file");
  expect_refused_unchanged(dir, "--out x.csv fifo", "fifo: is not a regular file");
  expect_refused_unchanged(dir, "--out folder in.csv", "--out folder: is a directory, not a file");
  expect_refused_unchanged(dir, "--out folder/ in.csv", "names a folder, not a file");
  expect_refused_unchanged(dir, "--out fifo in.csv", "--out fifo: is a special file");
  expect_refused_unchanged(dir, "--out x.csv --bvh fifo in.csv", "--bvh fifo: is a special file");
  expect_refused_unchanged(dir, "--out /dev/null in.csv", "--out /dev/null: is a special file");
  expect_refused_unchanged(dir, "--out x.csv --skeleton folder in.csv", "folder");
  // The other inputs go through io/file_io.hpp's read_file: refused, never waited on (a hang would be status 124).
  expect_refused_unchanged(dir, "--out x.csv --weights fifo in.csv", "fifo");
  expect_refused_unchanged(dir, "--out x.csv --skeleton fifo in.csv", "fifo");
  expect_refused_unchanged(dir, "--out x.csv --user-room fifo --avatar-room fifo in.csv", "fifo");
  // A write error says why.
  expect_refused_unchanged(dir, "in.csv", "cannot write to standard output: No space left on device", "> /dev/full");
}

TEST_CASE("standard output (--out -) gets the same rows as --out FILE", "[cli][hostile]") {
  const std::string dir = scratch("stdout");
  write_text(dir + "/in.csv", csv_text(session_cells(0.0, kShortRows)));
  REQUIRE(run_shell(dir, "--out file.csv in.csv").status == 0);
  REQUIRE(run_shell(dir, "--out - in.csv", "> piped.csv").status == 0);
  REQUIRE(run_shell(dir, "- < in.csv", "> stdin.csv").status == 0);
  CHECK(read_text(dir + "/piped.csv") == read_text(dir + "/file.csv"));
  CHECK(read_text(dir + "/stdin.csv") == read_text(dir + "/file.csv"));
}

TEST_CASE("Unix-epoch times come out exactly as they went in", "[cli][hostile]") {
  const std::string dir = scratch("epoch");
  const double t0 = 1765800000.123456;  // 2025-12-15, to the microsecond
  const auto rows = session_cells(t0, kShortRows);
  write_text(dir + "/in.csv", csv_text(rows));
  const Run r = run_shell(dir, "--out out.csv in.csv");
  INFO(r.err);
  REQUIRE(r.status == 0);
  std::stringstream out(read_text(dir + "/out.csv"));
  std::string line;
  std::getline(out, line);
  std::size_t n = 1;
  for (; std::getline(out, line); ++n) {
    REQUIRE(n < rows.size());
    std::stringstream cells(line);
    std::string frame, time;
    std::getline(cells, frame, ',');
    std::getline(cells, time, ',');
    double in_t = 0, out_t = 0;
    std::from_chars(rows[n][1].data(), rows[n][1].data() + rows[n][1].size(), in_t);
    std::from_chars(time.data(), time.data() + time.size(), out_t);
    CHECK(frame == rows[n][0]);
    CHECK(out_t == in_t);  // bit for bit: 7 significant digits would make every frame 1.765800e9
  }
  CHECK(n == rows.size());
}

TEST_CASE("every class of bad session CSV is refused: file, line, column, the problem in printable text",
          "[cli][hostile]") {
  const std::string dir = dir_with_earlier_outputs("bad-csv");
  struct Case {
    const char* name;
    std::string fragment;
    std::function<void(std::vector<std::vector<std::string>>&)> change;
    std::string raw_prefix;  // bytes before the file's text
    std::string forbidden = "";
  };
  const auto set = [](int row, const char* col, std::string value) {
    return [=](std::vector<std::vector<std::string>>& r) { r[std::size_t(row) + 1][column(col)] = value; };
  };
  const std::vector<Case> cases = {
      {"duplicate", "bad.csv:1:26: column 'tip_px' appears twice (columns 17 and 26)",
       [](auto& r) {
         for (auto& row : r) row.push_back(row[column("tip_px")]);
       },
       ""},
      {"bom", "bad.csv:1: starts with a UTF-8 byte-order mark", [](auto&) {}, "\xEF\xBB\xBF", "missing column"},
      {"hex", "bad.csv:5:18: column 'tip_py': '0x1p-2' is hexadecimal", set(3, "tip_py", "0x1p-2"), ""},
      {"inf", "bad.csv:3:3: column 'head_px': '-inf' is not finite", set(1, "head_px", "-inf"), ""},
      {"nan", "bad.csv:3:3: column 'head_px': 'NaN' is not finite", set(1, "head_px", "NaN"), ""},
      {"overflow", "bad.csv:4:12: column 'hand_pz': '1e400' is out of range: too large for a double",
       set(2, "hand_pz", "1e400"), "", "not a number"},
      {"underflow", "bad.csv:4:12: column 'hand_pz': '1e-400' is out of range: too small for a double",
       set(2, "hand_pz", "1e-400"), "", "not a number"},
      {"subnormal", "bad.csv:4:12: column 'hand_pz': '4e-310' is out of range: below the smallest normal double",
       set(2, "hand_pz", "4e-310"), "", "not a number"},
      {"long", "bad.csv:4:12: column 'hand_pz': a number of more than 64 characters",
       set(2, "hand_pz", "0." + std::string(70, '0') + "1"), ""},
      {"time-magnitude", "bad.csv:2:2: column 'time': '1e11' is out of range: more than 1e10 s", set(0, "time", "1e11"), ""},
      {"time-gap", "bad.csv:7:2: column 'time': 100 is 99.8", set(5, "time", "100"), ""},
      {"time-nan", "bad.csv:7:2: column 'time': 'nan' is not finite", set(5, "time", "nan"), ""},
      {"time-back", "bad.csv:7:2: column 'time': 0.1 does not come after the previous row's time",
       set(5, "time", "0.1"), ""},
      {"frame-repeat", "bad.csv:7:1: column 'frame': 4 does not come after the previous row's frame 4",
       set(5, "frame", "4"), ""},
      {"frame-back", "bad.csv:7:1: column 'frame': 2 does not come after the previous row's frame 4 (frame numbers "
                     "repeat or go back)",
       set(5, "frame", "2"), ""},
      {"frame-fraction", "bad.csv:7:1: column 'frame': '5.5' is not a whole number", set(5, "frame", "5.5"), ""},
      {"fingertip", "bad.csv:12:17: columns 'tip_px'..'tip_pz': the fingertip is ",
       set(10, "tip_px", "3"), ""},
      {"wrist", "bad.csv:12:10: columns 'hand_px'..'hand_pz': the wrist is",
       [](auto& r) {
         r[11][column("hand_px")] = "5";
         r[11][column("tip_px")] = "5.1";
       },
       ""},
      {"kilometres", "bad.csv:2:3: column 'head_px': '1e6' is out of range (more than 100 km", set(0, "head_px", "1e6"), ""},
      {"control-bytes", "bad.csv:3:4: column 'head_py': '1\\x01\\x1b[2J\\x00' is not a number",
       set(1, "head_py", std::string("1\x01\x1b[2J\0", 7)), "", "\x1b"},
      {"ragged", "bad.csv:9: 26 cells, the header has 25", [](auto& r) { r[8].push_back("1"); }, ""},
      {"unnamed", "bad.csv:1:26: column 26 has no name", [](auto& r) { r[0].push_back(""); }, ""},
      {"unprintable-name", "bad.csv:1:1: the column name 'fr\\x7fame' is not printable ASCII",
       [](auto& r) { r[0][0] = "fr\x7f" "ame"; }, ""},
      {"no-rows", "bad.csv: no data rows", [](auto& r) { r.resize(1); }, ""},
      {"empty", "bad.csv: empty file (no header row)", [](auto& r) { r.clear(); }, "\n \n"},
      {"long-line", "bad.csv:4: line longer than 65536 bytes", [](auto& r) { r[3][3] += std::string(70000, ' '); }, ""},
  };
  for (const Case& c : cases) {
    auto rows = session_cells(0.0, kShortRows);
    c.change(rows);
    write_text(dir + "/bad.csv", c.raw_prefix + csv_text(rows));
    const auto before = snapshot(dir);
    const Run r = run_shell(dir, "--out out.csv --bvh out.bvh bad.csv");
    INFO("case " << c.name << "\nstderr: " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(c.fragment) != std::string::npos);
    if (!c.forbidden.empty()) CHECK(r.err.find(c.forbidden) == std::string::npos);
    CHECK(snapshot(dir) == before);
  }
}

#if defined(__SANITIZE_ADDRESS__)
#define DEIXIS_CLI_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DEIXIS_CLI_ASAN 1
#endif
#endif

TEST_CASE("retarget streams: resident memory does not grow with the session", "[cli][memory]") {
#ifdef DEIXIS_CLI_ASAN
  SUCCEED("skipped under AddressSanitizer (its shadow memory is not the program's)");
#else
  const std::string dir = scratch("memory");
  // The peak resident set of one run (peak_rss: wait4's figure, from a small parent).
  const auto peak_kib = [&](long rows) {
    const std::string in = dir + "/s" + std::to_string(rows) + ".csv";
    REQUIRE(std::system(("\"" + std::string(DEIXIS_MAKE_LONG_SESSION) + "\" " + std::to_string(rows) + " \"" + in +
                         "\"").c_str()) == 0);
    const std::string cmd = "\"" + std::string(DEIXIS_PEAK_RSS) + "\" \"" + DEIXIS_CLI + "\" retarget --out \"" + in +
                            ".out\" --bvh \"" + in + ".bvh\" \"" + in + "\" 2> /dev/null > \"" + in + ".rss\"";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const long kib = std::atol(read_text(in + ".rss").c_str());
    // The run did the work: one output row and one BVH frame per session row.
    std::ifstream out(in + ".out");
    long lines = 0;
    for (std::string l; std::getline(out, l);) ++lines;
    CHECK(lines == rows + 1);
    std::ifstream bvh(in + ".bvh");
    bool counted = false;
    for (std::string l; std::getline(bvh, l) && !counted;)
      counted = l == "Frames: " + std::string(20 - std::to_string(rows).size(), ' ') + std::to_string(rows);
    CHECK(counted);
    for (const char* ext : {"", ".out", ".bvh", ".rss"}) fs::remove(in + ext);
    return kib;
  };
  const long small = peak_kib(10000), large = peak_kib(100000);
  INFO("peak resident: " << small << " KiB for 10,000 rows, " << large << " KiB for 100,000 rows");
  // Holding the 100,000 rows in any form would break these bounds: the
  // session's 19 MB of text, its 54 MB of output or 54 MB of BVH, the BVH
  // poses (1.4 kB each), or the parsed rows (0.13 kB each: 12 MB of growth).
  CHECK(large < 24 * 1024);
  CHECK(large - small < 4 * 1024);
#endif
}
