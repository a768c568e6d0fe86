// deixis: command-line entry point. Each subcommand lives in its own file.
#include <cstdio>
#include <cstring>

int run_retarget(int argc, char** argv);
#ifdef DEIXIS_HAVE_DEVICES
int run_devices(int argc, char** argv);
#endif

namespace {
void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: deixis <command> [options]\n"
               "commands:\n"
               "  retarget [options] SESSION.csv   retarget a tracked session to the avatar\n"
#ifdef DEIXIS_HAVE_DEVICES
               "  devices list|record|replay ...   Vive / HID device tools\n"
#endif
               "run 'deixis <command> --help' for a command's options\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage(stdout);
    return 0;
  }
  if (std::strcmp(argv[1], "retarget") == 0) return run_retarget(argc - 1, argv + 1);
#ifdef DEIXIS_HAVE_DEVICES
  if (std::strcmp(argv[1], "devices") == 0) return run_devices(argc - 1, argv + 1);
#endif
  std::fprintf(stderr, "deixis: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}
