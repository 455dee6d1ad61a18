#include "pointguard/app/dds/target_gate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace pointguard::app::dds {
namespace {

constexpr double kNsPerS = 1e9;

bool IsHand(Hand hand) { return hand == Hand::kRight || hand == Hand::kLeft; }

void Count(GateCounters* counters, Verdict verdict) {
  ++counters->by_verdict[static_cast<std::size_t>(verdict)];
}

}  // namespace

std::string_view ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kAccepted: return "accepted";
    case Verdict::kNonFinite: return "non_finite";
    case Verdict::kOutOfRange: return "out_of_range";
    case Verdict::kUnknownId: return "unknown_id";
    case Verdict::kWrongHand: return "wrong_hand";
    case Verdict::kDuplicateId: return "duplicate_id";
    case Verdict::kStale: return "stale";
    case Verdict::kFromFuture: return "from_future";
    case Verdict::kUnknownKind: return "unknown_kind";
  }
  return "?";
}

std::uint64_t GateCounters::rejected() const {
  return std::accumulate(by_verdict.begin() + 1, by_verdict.end(), std::uint64_t{0});
}

TargetGate::TargetGate(TargetGateConfig config) : config_(std::move(config)) {
  const auto& c = config_;
  const bool box_ok = c.workspace_min_B.allFinite() && c.workspace_max_B.allFinite() &&
                      (c.workspace_min_B.array() < c.workspace_max_B.array()).all();
  if (!box_ok) throw std::invalid_argument("TargetGateConfig: workspace_min_B must be below workspace_max_B");
  for (const double limit : {c.max_speed, c.max_age, c.max_object_radius, c.max_object_length}) {
    if (!(limit > 0.0) || !std::isfinite(limit)) {
      throw std::invalid_argument("TargetGateConfig: limit " + std::to_string(limit) +
                                  " must be positive and finite");
    }
  }
  if (!(c.max_clock_skew >= 0.0) || !std::isfinite(c.max_clock_skew)) {
    throw std::invalid_argument("TargetGateConfig: max_clock_skew " +
                                std::to_string(c.max_clock_skew) + " must be >= 0");
  }
  for (const auto& target : c.targets) {
    if (!IsHand(target.hand)) {
      throw std::invalid_argument("TargetGateConfig: target " + std::to_string(target.id) +
                                  " has no valid hand");
    }
  }
}

Verdict TargetGate::CheckStamp(std::int64_t stamp_ns, std::int64_t now_ns) const {
  // In double seconds: no overflow whatever a hostile stamp holds.
  const double age = (static_cast<double>(now_ns) - static_cast<double>(stamp_ns)) / kNsPerS;
  if (age > config_.max_age) return Verdict::kStale;
  if (age < -config_.max_clock_skew) return Verdict::kFromFuture;
  return Verdict::kAccepted;
}

Verdict TargetGate::CheckPoint(const Eigen::Vector3d& p_BT) const {
  if (!p_BT.allFinite()) return Verdict::kNonFinite;
  const bool inside = (p_BT.array() >= config_.workspace_min_B.array()).all() &&
                      (p_BT.array() <= config_.workspace_max_B.array()).all();
  return inside ? Verdict::kAccepted : Verdict::kOutOfRange;
}

Verdict TargetGate::Check(const TargetSample& target, std::int64_t now_ns) const {
  if (!target.v_BT.allFinite() || !std::isfinite(target.stale_age)) return Verdict::kNonFinite;
  if (const Verdict point = CheckPoint(target.p_BT); point != Verdict::kAccepted) return point;
  if (target.v_BT.norm() > config_.max_speed || target.stale_age < 0.0) return Verdict::kOutOfRange;
  if (!IsHand(target.hand)) return Verdict::kWrongHand;
  if (!config_.targets.empty()) {
    const auto known = std::find_if(config_.targets.begin(), config_.targets.end(),
                                    [&](const KnownTarget& k) { return k.id == target.id; });
    if (known == config_.targets.end()) return Verdict::kUnknownId;
    if (known->hand != target.hand) return Verdict::kWrongHand;
  }
  return CheckStamp(target.stamp_ns, now_ns);
}

Verdict TargetGate::Check(const CommandSample& command, std::int64_t now_ns) const {
  switch (command.kind) {
    case CommandKind::kEnableOcclusionAvoidance:
    case CommandKind::kDisableOcclusionAvoidance:
      break;
    case CommandKind::kAttachObject:
      if (!std::isfinite(command.object_radius) || !std::isfinite(command.object_length)) {
        return Verdict::kNonFinite;
      }
      if (!(command.object_radius > 0.0) || command.object_radius > config_.max_object_radius ||
          !(command.object_length >= 0.0) || command.object_length > config_.max_object_length) {
        return Verdict::kOutOfRange;
      }
      if (!IsHand(command.hand)) return Verdict::kWrongHand;
      break;
    case CommandKind::kDetachObject:
    case CommandKind::kClearManualTarget:
      if (!IsHand(command.hand)) return Verdict::kWrongHand;
      break;
    case CommandKind::kSetAvoidanceMode:
      if (command.avoidance_mode != AvoidanceMode::kClosestPair &&
          command.avoidance_mode != AvoidanceMode::kAllYellowPairs && command.avoidance_mode != AvoidanceMode::kTaskQp) {
        return Verdict::kUnknownKind;
      }
      break;
    case CommandKind::kSetManualTarget:
      if (const Verdict point = CheckPoint(command.p_BT); point != Verdict::kAccepted) return point;
      if (!IsHand(command.hand)) return Verdict::kWrongHand;
      break;
    default:
      return Verdict::kUnknownKind;
  }
  return CheckStamp(command.stamp_ns, now_ns);
}

std::uint32_t TargetGate::Filter(TargetsSample* targets, std::int64_t now_ns) {
  const std::uint32_t received = std::min<std::uint32_t>(targets->count, TargetsSample::kCapacity);
  const Verdict message_stamp = CheckStamp(targets->stamp_ns, now_ns);
  std::uint32_t kept = 0;
  for (std::uint32_t i = 0; i < received; ++i) {
    const TargetSample& target = targets->targets[i];
    Verdict verdict = message_stamp != Verdict::kAccepted ? message_stamp : Check(target, now_ns);
    if (verdict == Verdict::kAccepted) {
      const auto end = targets->targets.begin() + kept;
      const bool duplicate = std::any_of(targets->targets.begin(), end,
                                         [&](const TargetSample& k) { return k.id == target.id; });
      if (duplicate) verdict = Verdict::kDuplicateId;
    }
    Count(&target_counters_, verdict);
    if (verdict == Verdict::kAccepted) targets->targets[kept++] = target;
  }
  targets->count = kept;
  return kept;
}

bool TargetGate::Admit(const CommandSample& command, std::int64_t now_ns) {
  const Verdict verdict = Check(command, now_ns);
  Count(&command_counters_, verdict);
  return verdict == Verdict::kAccepted;
}

}  // namespace pointguard::app::dds
