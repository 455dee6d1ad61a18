#pragma once
// The gate every received Targets and Command message passes before it may reach a
// controller. Whatever arrives over the network is untrusted: NaN, infinities, absurd
// positions, ids nobody tracks, enum values outside the IDL's constants, stamps too old to
// act on or from the future. Each is rejected and counted by reason; only accepted data
// goes on. Pure apart from its counters: the time is an argument.
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pointguard/app/dds/samples.h"

namespace pointguard::app::dds {

enum class Verdict : std::uint8_t {
  kAccepted,
  kNonFinite,     // NaN or infinity in a number
  kOutOfRange,    // position outside the workspace, speed or size beyond the limits
  kUnknownId,     // a target id that is not configured
  kWrongHand,     // a hand value that is not HAND_RIGHT/HAND_LEFT, or not the id's hand
  kDuplicateId,   // the same id twice in one message (the later one is rejected)
  kStale,         // stamp older than max_age
  kFromFuture,    // stamp later than now + max_clock_skew
  kUnknownKind,   // a command kind or avoidance mode outside Command_Constants
};
inline constexpr std::size_t kVerdictCount = 9;
std::string_view ToString(Verdict verdict);

// How many inputs got each verdict.
struct GateCounters {
  std::array<std::uint64_t, kVerdictCount> by_verdict{};
  std::uint64_t accepted() const { return by_verdict[0]; }
  std::uint64_t rejected() const;
  std::uint64_t count(Verdict verdict) const { return by_verdict[static_cast<std::size_t>(verdict)]; }
};

struct KnownTarget {
  std::uint32_t id = 0;  // AprilTag id
  Hand hand = Hand::kRight;
};

struct TargetGateConfig {
  // The targets the robot tracks; empty accepts any id with a valid hand.
  std::vector<KnownTarget> targets;
  // Positions p_BT outside this box are rejected [m]: far beyond any humanoid's reach, but
  // wide enough for the paper's "targets far outside the range" experiment.
  Eigen::Vector3d workspace_min_B{-3.0, -3.0, -1.0};
  Eigen::Vector3d workspace_max_B{3.0, 3.0, 3.0};
  double max_speed = 10.0;        // [m/s] of v_BT
  double max_age = 0.5;           // [s] a stamp older than this is stale (5 perception frames)
  double max_clock_skew = 0.05;   // [s] a stamp may be this far in the future
  double max_object_radius = 0.3;  // [m] body-schema capsule
  double max_object_length = 1.5;  // [m]
};

class TargetGate {
 public:
  explicit TargetGate(TargetGateConfig config);

  // The verdict on one target or command received at `now_ns` (wall clock). Pure.
  Verdict Check(const TargetSample& target, std::int64_t now_ns) const;
  Verdict Check(const CommandSample& command, std::int64_t now_ns) const;

  // Keeps the accepted targets of `targets`, in order, and counts every verdict. A message
  // whose own stamp is stale or from the future rejects all its targets. Returns the count
  // kept (targets->count afterwards).
  std::uint32_t Filter(TargetsSample* targets, std::int64_t now_ns);
  // Counts the verdict on `command`; true when it is accepted.
  bool Admit(const CommandSample& command, std::int64_t now_ns);

  const GateCounters& target_counters() const { return target_counters_; }
  const GateCounters& command_counters() const { return command_counters_; }
  const TargetGateConfig& config() const { return config_; }

 private:
  Verdict CheckStamp(std::int64_t stamp_ns, std::int64_t now_ns) const;
  Verdict CheckPoint(const Eigen::Vector3d& p_BT) const;

  TargetGateConfig config_;
  GateCounters target_counters_;
  GateCounters command_counters_;
};

}  // namespace pointguard::app::dds
