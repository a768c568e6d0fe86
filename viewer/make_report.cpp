// make_report: the HTML report from files, through the same function as
// `deixis retarget --html` (for tests and for reports of earlier runs).
//   make_report [--session S.csv] [--output O.csv] [--bvh B.bvh] [--user-room R.json]
//               [--avatar-room R.json] [--user-yaw DEG] [--avatar-yaw DEG] [--title T] -o REPORT.html
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../io/file_io.hpp"
#include "report.hpp"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "make_report: %s\n"
               "usage: make_report [--session S.csv] [--output O.csv] [--bvh B.bvh] [--user-room R.json]\n"
               "                   [--avatar-room R.json] [--user-yaw DEG] [--avatar-yaw DEG] [--title T] -o REPORT.html\n",
               why);
  return 2;
}

std::string base_name(const std::string& p) {
  const std::size_t k = p.find_last_of('/');
  return k == std::string::npos ? p : p.substr(k + 1);
}

}  // namespace

int main(int argc, char** argv) {
  deixis::ReportInputs in;
  std::string out;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("'" + a + "' needs a value").c_str());
    const std::string v = argv[++i];
    const auto load = [&](std::string& text, std::string& name) {
      const deixis::Status s = deixis::read_file(v, text);
      if (!s) {
        std::fprintf(stderr, "make_report: %s\n", s.message().c_str());
        std::exit(2);
      }
      name = base_name(v);
      inputs.push_back(v);
    };
    const auto number = [&](std::optional<double>& dst) {
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') std::exit(usage((a + ": '" + v + "' is not a number").c_str()));
      dst = d;
    };
    if (a == "--session") load(in.session_csv, in.session_name);
    else if (a == "--output") load(in.output_csv, in.output_name);
    else if (a == "--bvh") load(in.bvh, in.bvh_name);
    else if (a == "--user-room") load(in.user_room_json, in.user_room_name);
    else if (a == "--avatar-room") load(in.avatar_room_json, in.avatar_room_name);
    else if (a == "--user-yaw") number(in.user_root_yaw_deg);
    else if (a == "--avatar-yaw") number(in.avatar_root_yaw_deg);
    else if (a == "--title") in.title = v;
    else if (a == "-o" || a == "--out") out = v;
    else return usage(("unknown option '" + a + "'").c_str());
  }
  if (out.empty()) return usage("-o REPORT.html is required");
  // Never write the report over one of its own inputs.
  for (const std::string& p : inputs)
    if (deixis::file_id(p) == deixis::file_id(out)) {
      std::fprintf(stderr, "make_report: %s: is also an input (%s); not overwritten\n", out.c_str(), p.c_str());
      return 2;
    }
  const deixis::Status s = deixis::write_html_report(out, in);
  if (!s) {
    std::fprintf(stderr, "make_report: %s\n", s.message().c_str());
    return 2;
  }
  std::printf("make_report: wrote %s\n", out.c_str());
  return 0;
}
