// ik_avatar: the IK-only avatar of the naturalness evaluation (the paper's IK
// comparison, section 5.1.2). Reads effectors, one frame per line on stdin as
// the network's 21 output numbers (head 6D, head position, hand 6D, hand
// position, fingertip in the hand frame; the avatar's root frame, metres),
// solves the built-in skeleton of the given height with ik/ (CCD, warm-started
// frame to frame), and writes per frame the solved head, wrist (position and
// quaternion x y z w of the tracked frame, columns right, up, forward) and
// fingertip, root frame, as CSV on stdout.
//
//   ik_avatar HEIGHT_M < effectors.csv > solved.csv
//
// Exit status 2 with the line named for a malformed row or a bad height.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "engine/end_effectors.hpp"
#include "ik/default_skeleton.hpp"
#include "ik/solver.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ik_avatar HEIGHT_M < effectors.csv > solved.csv\n";
    return 2;
  }
  char* end = nullptr;
  errno = 0;
  const float height = std::strtof(argv[1], &end);
  if (errno != 0 || end == argv[1] || *end != '\0' || !(height >= 0.5f && height <= 2.5f)) {
    std::cerr << "ik_avatar: height '" << argv[1] << "' is not a number in 0.5 .. 2.5 m\n";
    return 2;
  }
  const deixis::ik::Skeleton skeleton = deixis::ik::default_skeleton(height);
  deixis::ik::SkeletonPose pose;
  deixis::ik::IkJob job;
  job.skeleton = &skeleton;
  job.warm_start = &pose;
  job.output = &pose;
  std::cout << "head_px,head_py,head_pz,head_qx,head_qy,head_qz,head_qw,"
               "hand_px,hand_py,hand_pz,hand_qx,hand_qy,hand_qz,hand_qw,tip_px,tip_py,tip_pz\n";
  std::string line;
  long line_no = 0;
  while (std::getline(std::cin, line)) {
    ++line_no;
    float y[deixis::kOutputs];
    std::istringstream in(line);
    int k = 0;
    std::string cell;
    while (k < deixis::kOutputs && std::getline(in, cell, ',')) {
      char* cell_end = nullptr;
      y[k] = std::strtof(cell.c_str(), &cell_end);
      if (cell_end == cell.c_str()) break;
      ++k;
    }
    if (k != deixis::kOutputs || std::getline(in, cell, ',')) {
      std::cerr << "ik_avatar: stdin line " << line_no << ": expected " << deixis::kOutputs << " numbers\n";
      return 2;
    }
    if (deixis::decode_end_effectors(y, job.effectors) == deixis::DecodeStatus::non_finite) {
      std::cerr << "ik_avatar: stdin line " << line_no << ": a number is not finite\n";
      return 2;
    }
    const char* why = nullptr;
    if (!job.Validate(&why)) {
      std::cerr << "ik_avatar: stdin line " << line_no << ": " << why << "\n";
      return 2;
    }
    job.Run();
    const auto out = [](const Eigen::Vector3f& p) {
      return std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z());
    };
    const auto quat = [](const Eigen::Quaternionf& q) {
      return std::to_string(q.x()) + "," + std::to_string(q.y()) + "," + std::to_string(q.z()) + "," +
             std::to_string(q.w());
    };
    // The tracked frames (the network's convention), not the joints' own axes.
    const Eigen::Quaternionf head = pose.rotation_world[skeleton.head] * skeleton.head_frame_in_joint;
    const Eigen::Quaternionf hand = pose.rotation_world[skeleton.wrist] * skeleton.hand_frame_in_joint;
    std::cout << out(pose.position_world[skeleton.head]) << "," << quat(head) << ","
              << out(pose.position_world[skeleton.wrist]) << "," << quat(hand) << ","
              << out(pose.position_world[skeleton.tip]) << "\n";
  }
  return 0;
}
