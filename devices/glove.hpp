// Hi5 gloves. Noitom has never published the glove's USB protocol and nobody
// has reverse-engineered it, so there is no decoder here and no guessed byte
// layout. What exists: the glove interface the rest of the pipeline uses, a
// documented glove-frame file format (frames decoded elsewhere, or written by
// a future decoder), raw HID recording of the glove (raw_recording.hpp), and a
// hand model that gives the index fingertip when no glove is present.
//
// Hand frame (columns r, u, f, as in the model's output rows 18-20): origin at
// the wrist centre, f toward the fingertips, u out of the back of the hand,
// r = u x f. Metres.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "pose.hpp"

namespace deixis::devices {

enum class Finger : std::uint8_t { thumb, index, middle, ring, little };
inline constexpr std::size_t kFingers = 5, kJointsPerFinger = 3;

/// One glove sample. Joint rotations are each joint relative to its parent
/// (proximal relative to the hand frame), order: finger-major, proximal to distal.
struct GloveFrame {
  double time_s = 0.0;
  std::array<Eigen::Quaterniond, kFingers * kJointsPerFinger> joint_rotations{};
  Eigen::Vector3d index_tip_hand = Eigen::Vector3d::Zero();  ///< hand frame, metres

  const Eigen::Quaterniond& joint(Finger f, std::size_t j) const {
    return joint_rotations[static_cast<std::size_t>(f) * kJointsPerFinger + j];
  }
};

/// Anything that yields glove frames: a file, a future live decoder.
class GloveSource {
 public:
  virtual ~GloveSource() = default;
  /// Next frame in time order; false at the end (or while none is available).
  virtual bool next(GloveFrame& out) = 0;
};

/// Glove-frame files (text, one frame per line, '#' comments):
///   line 1: "deixis-glove-frames 1 right" (or "left")
///   then:   t  15 x (qw qx qy qz)  tip_x tip_y tip_z      -- 64 numbers
/// Times must not decrease, quaternions must have norm 1 +/- 1e-3 (they are
/// renormalised), the fingertip must be within 0.5 m of the wrist.
struct GloveFile {
  bool right_hand = true;
  std::vector<GloveFrame> frames;
};

/// Parses a glove-frame file held in memory; on error returns false and sets
/// `error` to what is wrong and on which line.
bool parse_glove_frames(const std::string& text, GloveFile& out, std::string& error);
/// Writes frames in the same format to `path` (via a temporary file and rename).
std::string write_glove_frames(const std::string& path, const GloveFile& file);

/// Replays a parsed file. Owns the frames.
class GloveFileSource final : public GloveSource {
 public:
  explicit GloveFileSource(GloveFile file) : file_(std::move(file)) {}
  bool next(GloveFrame& out) override {
    if (next_ >= file_.frames.size()) return false;
    out = file_.frames[next_++];
    return true;
  }

 private:
  GloveFile file_;
  std::size_t next_ = 0;
};

/// Fingertip without a glove: an extended index finger along the hand's f
/// axis, its reach scaled by body height (hand length = 0.108 x height,
/// Drillis and Contini's segment ratio; the index tip reaches 0.94 of it).
struct HandModelSettings {
  double height_m = 1.70;
  double hand_length_per_height = 0.108;
  double index_reach_per_hand_length = 0.94;
  double index_lateral_m = 0.0;  ///< offset along r, if the wrist tracker sits off the index line
};

/// Index fingertip in the hand frame, metres.
Eigen::Vector3d model_index_tip_hand(const HandModelSettings& s);
/// Index fingertip in the wrist pose's parent frame.
inline Eigen::Vector3d model_index_tip(const Pose& hand_parent, const HandModelSettings& s) {
  return hand_parent.apply(model_index_tip_hand(s));
}

}  // namespace deixis::devices
