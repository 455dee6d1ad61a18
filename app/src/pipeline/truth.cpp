#include "truth.h"
#include "pointguard/app/hands.h"

namespace pointguard::app {

FrameTruth SimTruth(const SimCapture& capture) {
  FrameTruth truth;
  truth.known_visibility = true;
  for (std::size_t i = 0; i < 2; ++i) {
    truth.p_W[i] = capture.X_WT[i].translation();
    truth.hidden[i] = capture.hidden[i];
    truth.countable[i] = capture.visible[i];
  }
  return truth;
}

FrameTruth DatasetTruth(const RunSetup& s, std::int64_t t_ns) {
  FrameTruth truth;
  if (s.reader == nullptr) return truth;
  const datasets::TargetsDescription& targets = s.perception->targets();
  for (const datasets::TargetPoint& p : s.reader->TruthAt(t_ns)) {
    const datasets::TargetSpec* spec = targets.Find(p.id);
    if (spec == nullptr) continue;
    const std::size_t hand = HandIndex(spec->hand);
    if (!truth.p_W[hand]) truth.p_W[hand] = s.X_WB0 * p.p_BT;
  }
  const auto corners = s.reader->CornersAt(t_ns);
  if (!corners.empty()) {
    truth.known_visibility = true;
    truth.countable = {true, true};
    for (const datasets::CornerTruth& c : corners) {
      const datasets::TargetSpec* spec = targets.Find(c.id);
      if (spec == nullptr) continue;
      const std::size_t hand = HandIndex(spec->hand);
      if (c.visibility == datasets::Visibility::kOccluded) truth.hidden[hand] = true;
      if (c.visibility != datasets::Visibility::kVisible) truth.countable[hand] = false;
    }
  }
  return truth;
}

std::array<std::optional<Eigen::Vector3d>, 2> TickTruth::At(std::int64_t t_ns) {
  std::array<std::optional<Eigen::Vector3d>, 2> out;
  if (s_.world) {
    const auto X_WT = s_.world->TargetPoses(1e-9 * static_cast<double>(t_ns - s_.start_ns));
    for (std::size_t i = 0; i < 2; ++i) out[i] = X_WT[i].translation();
    return out;
  }
  if (s_.reader == nullptr) return out;
  const auto& times = s_.reader->timestamps_ns();
  while (next_ < times.size() && times[next_] <= t_ns) {
    const FrameTruth truth = DatasetTruth(s_, times[next_]);
    for (std::size_t i = 0; i < 2; ++i) {
      if (truth.p_W[i]) last_[i] = truth.p_W[i];
    }
    ++next_;
  }
  return last_;
}

}  // namespace pointguard::app
