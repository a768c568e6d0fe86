// Writes examples/demo-session.csv: a 1.70 m user points at three targets
// and touches two, each with a different counterpart in the avatar's room.
// The README's first command retargets it; a test checks that the committed
// file is what this program writes.
#include <cstdio>

#include "demo_session_acts.hpp"
#include "session_csv_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_demo_session OUT.csv\n");
    return 2;
  }
  using namespace deixis::testing;
  deixis::RootFrame user;
  user.origin_world = Eigen::Vector3f(0.0f, 1.6f, 0.0f);
  deixis::RootFrame avatar;  // the avatar's room coordinates are its root frame
  const std::vector<DeicticAct> acts = demo_session_acts();
  write_session_csv(argv[1], synthetic_session(acts, user, avatar, 1.0f));
  return 0;
}
