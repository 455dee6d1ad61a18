#pragma once
// The two hands the controller points with, in the order of the model's end-effectors.

#include <array>
#include <cstddef>

namespace pointguard::control {

enum class Hand { kRight = 0, kLeft = 1 };
inline constexpr int kNumHands = 2;
inline constexpr std::array<Hand, kNumHands> kHands = {Hand::kRight, Hand::kLeft};
inline const char* HandName(Hand hand) { return hand == Hand::kRight ? "right" : "left"; }
inline constexpr size_t HandIndex(Hand hand) { return static_cast<size_t>(hand); }

}  // namespace pointguard::control
