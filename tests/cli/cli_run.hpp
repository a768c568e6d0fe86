#pragma once
// Runs the `deixis` program built beside the tests and captures its output.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace deixis::testing {

struct CliResult {
  int status = -1;
  std::string err;
};

inline CliResult run_deixis(const std::string& args, const std::string& tag) {
  const std::string err_path = std::string(DEIXIS_BINARY_DIR) + "/tests/cli-" + tag + ".stderr";
  const std::string cmd = std::string("\"") + DEIXIS_CLI + "\" " + args + " 2> \"" + err_path + "\" > /dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

inline bool file_exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}

}  // namespace deixis::testing
