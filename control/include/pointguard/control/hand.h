#pragma once
// The two hands the controller points with, in the order of the model's end-effectors.

#include <array>
#include <cstddef>

namespace pointguard::control {

enum class Hand { kRight = 0, kLeft = 1 };
inline constexpr int kNumHands = 2;
inline constexpr std::array<Hand, kNumHands> kHands = {Hand::kRight, Hand::kLeft};
inline const char* HandName(Hand hand) { return hand == Hand::kRight ? "right" : "left"; }
// 0 for the right hand, 1 for the left; any other value (a received sample before a gate has
// checked it) counts as the right hand, so an index never leaves the arrays.
inline constexpr std::size_t HandIndex(Hand hand) { return hand == Hand::kLeft ? 1 : 0; }

}  // namespace pointguard::control
