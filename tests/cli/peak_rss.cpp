// peak_rss COMMAND [ARG ...]: runs COMMAND and prints its peak resident set
// in KiB (wait4's ru_maxrss), then exits with COMMAND's status. A small
// process of its own, so that the figure is COMMAND's: a child forked from a
// large process (a test) would carry that process's size into ru_maxrss
// across exec (Linux keeps the larger of the two).
#include <cstdio>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: peak_rss COMMAND [ARG ...]\n");
    return 2;
  }
  const pid_t pid = ::fork();
  if (pid < 0) return 2;
  if (pid == 0) {
    ::execv(argv[1], argv + 1);
    ::_exit(127);
  }
  int raw = 0;
  struct rusage use {};
  if (::wait4(pid, &raw, 0, &use) != pid) return 2;
  std::printf("%ld\n", use.ru_maxrss);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
}
