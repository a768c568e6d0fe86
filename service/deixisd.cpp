// deixisd: the headset-side daemon. `deixisd CONFIG.json` (service/README.md).
// SIGTERM or SIGINT stops it cleanly; SIGHUP reloads the configuration.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "daemon/daemon.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_reload = 0;
void on_stop(int) { g_stop = 1; }
void on_reload(int) { g_reload = 1; }
}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: deixisd CONFIG.json\n"
                "The deixis site daemon: retargets the local user's tracking to their avatar at the other\n"
                "sites, and plays the remote users' avatars to the local renderer. See service/README.md.\n"
                "  deixisd --check CONFIG.json   validate the configuration and exit\n");
    return 0;
  }
  const bool check = argc == 3 && std::strcmp(argv[1], "--check") == 0;
  if (argc != 2 && !check) {
    std::fprintf(stderr, "usage: deixisd [--check] CONFIG.json\n");
    return 2;
  }
  const std::string path = argv[argc - 1];
  deixis::Result<deixis::service::DaemonConfig> config = deixis::service::load_config(path);
  if (!config) {
    std::fprintf(stderr, "deixisd: %s\n", config.status.message().c_str());
    return 2;
  }
  if (check) {
    std::printf("deixisd: %s: valid\n", path.c_str());
    return 0;
  }
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sa.sa_handler = on_reload;
  sigaction(SIGHUP, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  deixis::service::Daemon daemon;
  const deixis::Status s = daemon.start(config.value);
  if (!s) {
    std::fprintf(stderr, "deixisd: %s\n", s.message().c_str());
    return 2;
  }
  std::fprintf(stderr, "deixisd: site %u (%s) running; link on %s\n", unsigned(config.value.site), config.value.name.c_str(),
               deixis::service::address_text(daemon.link().local_address()).c_str());
  while (!g_stop) {
    daemon.run_once(0.005);
    if (g_reload) {
      g_reload = 0;
      deixis::Result<deixis::service::DaemonConfig> next = deixis::service::load_config(path);
      const deixis::Status r = next ? daemon.reload(next.value) : next.status;
      std::fprintf(stderr, "deixisd: reload: %s\n", r ? "applied" : r.message().c_str());
    }
  }
  std::fprintf(stderr, "deixisd: stopping: %s\n", daemon.metrics_line().c_str());
  daemon.stop();
  return 0;
}
