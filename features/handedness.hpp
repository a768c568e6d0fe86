#pragma once
// The one handedness type: which hand a person points and touches with, and
// which hand a model was trained on. A left-handed user runs through a
// right-handed model mirrored about the root's sagittal plane (mirror.hpp).
namespace deixis {

enum class Hand { right, left };

inline constexpr Hand other_hand(Hand h) noexcept { return h == Hand::right ? Hand::left : Hand::right; }
inline constexpr const char* hand_name(Hand h) noexcept { return h == Hand::right ? "right" : "left"; }

}  // namespace deixis
