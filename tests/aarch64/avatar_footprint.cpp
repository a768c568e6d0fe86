// avatar_footprint [engine|engine+ik|window|window-plain] [FRAMES]: what one
// avatar costs on the architecture this is built for, in figures an emulator
// does not distort: the size of the per-avatar objects, the heap one
// avatar's construction takes (mallinfo2), the resident memory 100 more
// avatars add, and (with FRAMES > 0) FRAMES frames of the demo session run,
// so that an instruction counter around two runs (tests/aarch64/measure.sh:
// 0 and 570 frames) gives the instructions of one frame. `window` and
// `window-plain` instead run FRAMES whole-window forwards on one avatar's
// windows, through the dispatched kernels (forward_window) and through the
// plain Eigen path (forward_window_plain). Not a test: it prints, and fails
// only when it cannot run.
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cli/session_csv.hpp"
#include "engine/kernels/dispatch.hpp"
#include "engine/forward_plain.hpp"
#include "engine/model.hpp"
#include "engine/retargeter.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"
#include "io/file_io.hpp"
#include "weights/default_model.hpp"

namespace {

// Bytes malloc has handed out and not taken back (Eigen's aligned blocks
// included, which bypass operator new).
std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// Resident set of the process in bytes (/proc/self/statm, field 2 in pages).
long resident_bytes() {
  std::string text;
  if (!deixis::read_file("/proc/self/statm", text)) return -1;
  long pages_total = 0, pages_resident = 0;
  if (std::sscanf(text.c_str(), "%ld %ld", &pages_total, &pages_resident) != 2) return -1;
  return pages_resident * 4096L;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "engine";
  const long frames_wanted = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 0;
  const bool window_mode = mode == "window" || mode == "window-plain";
  if ((mode != "engine" && mode != "engine+ik" && !window_mode) || frames_wanted < 0) {
    std::fprintf(stderr, "usage: avatar_footprint [engine|engine+ik|window|window-plain] [FRAMES]\n");
    return 2;
  }

  const deixis::weights::LoadResult loaded = deixis::weights::load_default_model();
  if (!loaded) {
    std::fprintf(stderr, "avatar_footprint: %s\n", loaded.error.c_str());
    return 1;
  }
  std::vector<deixis::cli::SessionFrame> session;
  std::string error;
  if (!deixis::cli::read_session_csv(std::string(DEIXIS_SOURCE_DIR) + "/examples/demo-session.csv", session, error)) {
    std::fprintf(stderr, "avatar_footprint: %s\n", error.c_str());
    return 1;
  }
  if (session.size() < 30) {
    std::fprintf(stderr, "avatar_footprint: the demo session has %zu frames, fewer than 30\n", session.size());
    return 1;
  }

  deixis::RetargeterConfig config;
  config.user_root_world =
      deixis::calibrate_root(session.front().user.head_position, session.front().user.head_rotation);

  // One avatar as the CLI builds it: the Retargeter, its skeleton, its pose.
  const std::size_t heap_before = heap_in_use();
  auto avatar = std::make_unique<deixis::Retargeter>(loaded.model, config);
  const std::size_t retargeter_heap = heap_in_use() - heap_before;
  auto skeleton = std::make_unique<deixis::ik::Skeleton>(deixis::ik::default_skeleton(1.70f, deixis::Hand::right));
  auto pose = std::make_unique<deixis::ik::SkeletonPose>();
  const std::size_t avatar_heap = heap_in_use() - heap_before;

  // 100 more avatars (Retargeter, skeleton and pose each): the resident growth.
  std::vector<std::unique_ptr<deixis::Retargeter>> more;
  std::vector<std::unique_ptr<deixis::ik::Skeleton>> more_skeletons;
  std::vector<std::unique_ptr<deixis::ik::SkeletonPose>> more_poses;
  more.reserve(100);
  more_skeletons.reserve(100);
  more_poses.reserve(100);
  const long rss_before = resident_bytes();
  for (int k = 0; k < 100; ++k) {
    more.push_back(std::make_unique<deixis::Retargeter>(loaded.model, config));
    more_skeletons.push_back(std::make_unique<deixis::ik::Skeleton>(*skeleton));
    more_poses.push_back(std::make_unique<deixis::ik::SkeletonPose>());
    // A second of frames fills the windows and touches every page, as a running avatar does.
    for (std::size_t n = 0; n < 30; ++n)
      more.back()->step(session[n].user, session[n].user_target_world, session[n].avatar_target_world);
  }
  const long rss_after = resident_bytes();

  deixis::ik::IkJob job;
  job.skeleton = skeleton.get();
  job.root = config.avatar_root_world;
  job.settings.algorithm = deixis::ik::Algorithm::ccd;
  job.warm_start = pose.get();
  job.output = pose.get();
  double checksum = 0.0;
  if (window_mode) {
    // The windows of an avatar 30 frames in (the demo session's start).
    const deixis::InputWindow user = more.front()->user_window(), avatar_window = more.front()->avatar_window();
    auto scratch = std::make_unique<deixis::ForwardScratch>();
    deixis::NetworkOutput y;
    for (long n = 0; n < frames_wanted; ++n) {
      if (mode == "window")
        deixis::forward_window(*loaded.model, user, avatar_window, y, *scratch);
      else
        deixis::forward_window_plain(*loaded.model, user, avatar_window, y, *scratch);
      checksum += double(y.sum());
    }
  }
  for (long n = 0; !window_mode && n < frames_wanted; ++n) {
    const auto& f = session[static_cast<std::size_t>(n) % session.size()];
    avatar->step(f.user, f.user_target_world, f.avatar_target_world);
    if (mode == "engine+ik") {
      job.effectors = avatar->effectors().root;
      if (!job.Run()) {
        std::fprintf(stderr, "avatar_footprint: IK failed at frame %ld\n", n);
        return 1;
      }
      checksum += double(pose->position_world[0].x());
    }
    checksum += double(avatar->effectors().y.sum());
  }

  std::printf("sizeof(Retargeter)            %8zu bytes (per avatar; holds its windows and scratch)\n",
              sizeof(deixis::Retargeter));
  std::printf("sizeof(ik::Skeleton)          %8zu bytes (per avatar)\n", sizeof(deixis::ik::Skeleton));
  std::printf("sizeof(ik::SkeletonPose)      %8zu bytes (per avatar)\n", sizeof(deixis::ik::SkeletonPose));
  std::printf("sizeof(ModelWeights)          %8zu bytes (shared by every avatar)\n", sizeof(deixis::ModelWeights));
  std::printf("heap of one avatar            %8zu bytes (Retargeter alone: %zu; malloc's own headers included)\n",
              avatar_heap, retargeter_heap);
  if (rss_before > 0 && rss_after > 0)
    std::printf("resident growth per avatar    %8ld bytes (100 avatars, each run for 30 frames)\n",
                (rss_after - rss_before) / 100);
  std::printf("frames run                    %8ld (%s; kernels %s; checksum %.6g)\n", frames_wanted, mode.c_str(),
              deixis::best_network_kernels().isa, checksum);
  return 0;
}
