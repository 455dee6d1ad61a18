#include "pointguard/app/record/handoff_csv.h"

#include <array>
#include "pointguard/app/hands.h"

namespace pointguard::app {
namespace {

constexpr std::array<const char*, control::kNumHands> kHandPrefix = {"right_", "left_"};
constexpr std::array<const char*, 10> kTrackColumns = {"has", "id", "initialized", "t_ns", "x0",
                                                       "x1",  "x2", "x3",          "x4",   "x5"};
constexpr int kPoseColumns = 12;  // X_WF: the rotation row-major, then the translation
// After both hands' tracks, so that older files keep their columns: whether the latest frame
// sighted each target and its covariance (row-major), which decide when a prediction is lost.
constexpr int kCovarianceColumns = 36;

}  // namespace

std::vector<std::string> HandoffColumns() {
  std::vector<std::string> columns = {"tick", "now_ns", "capture_ns", "frame"};
  for (int k = 0; k < kPoseColumns; ++k) columns.push_back("X_WF_" + std::to_string(k));
  for (const char* hand : kHandPrefix) {
    for (const char* c : kTrackColumns) columns.push_back(std::string(hand) + c);
  }
  for (const char* hand : kHandPrefix) {
    columns.push_back(std::string(hand) + "visible");
    for (int k = 0; k < kCovarianceColumns; ++k) columns.push_back(std::string(hand) + "P" + std::to_string(k));
  }
  return columns;
}

void FillHandoffRow(std::int64_t tick, std::int64_t now_ns, const TargetHandoff& h, LogRow& row) {
  std::size_t c = 0;
  row.Set(c++, tick);
  row.Set(c++, now_ns);
  row.Set(c++, h.capture_ns);
  row.Set(c++, h.frame_index);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) row.Set(c++, h.X_WF.linear()(r, k));
  }
  for (int k = 0; k < 3; ++k) row.Set(c++, h.X_WF.translation()[k]);
  for (std::size_t hand = 0; hand < control::kNumHands; ++hand) {
    const perception::TargetTrack& t = h.tracks[hand];
    row.Set(c++, h.has_track[hand] ? 1 : 0);
    row.Set(c++, t.id);
    row.Set(c++, t.initialized ? 1 : 0);
    row.Set(c++, t.t_ns);
    for (int k = 0; k < 6; ++k) row.Set(c++, t.x[k]);
  }
  for (std::size_t hand = 0; hand < control::kNumHands; ++hand) {
    const perception::TargetTrack& t = h.tracks[hand];
    row.Set(c++, t.visible ? 1 : 0);
    for (int k = 0; k < kCovarianceColumns; ++k) row.Set(c++, t.P(k / 6, k % 6));
  }
}

std::vector<RecordedHandoff> ReadHandoffs(const LogTable& inputs) {
  const std::vector<std::int64_t> tick = inputs.Int64s("tick"), now = inputs.Int64s("now_ns");
  const std::vector<std::int64_t> capture = inputs.Int64s("capture_ns"), frame = inputs.Int64s("frame");
  std::array<std::vector<double>, kPoseColumns> X;
  for (int k = 0; k < kPoseColumns; ++k) X[static_cast<std::size_t>(k)] = inputs.Doubles("X_WF_" + std::to_string(k));
  struct HandColumns {
    std::vector<std::int64_t> has, id, initialized, t_ns;
    std::array<std::vector<double>, 6> x;
    std::vector<std::int64_t> visible;  // empty in files written before these columns
    std::array<std::vector<double>, kCovarianceColumns> P;
  };
  std::array<HandColumns, control::kNumHands> hands;
  for (std::size_t h = 0; h < control::kNumHands; ++h) {
    const std::string p = kHandPrefix[h];
    hands[h].has = inputs.Int64s(p + "has");
    hands[h].id = inputs.Int64s(p + "id");
    hands[h].initialized = inputs.Int64s(p + "initialized");
    hands[h].t_ns = inputs.Int64s(p + "t_ns");
    for (int k = 0; k < 6; ++k) hands[h].x[static_cast<std::size_t>(k)] = inputs.Doubles(p + "x" + std::to_string(k));
    if (inputs.HasColumn(p + "visible")) {
      hands[h].visible = inputs.Int64s(p + "visible");
      for (int k = 0; k < kCovarianceColumns; ++k) hands[h].P[static_cast<std::size_t>(k)] = inputs.Doubles(p + "P" + std::to_string(k));
    }
  }
  std::vector<RecordedHandoff> out(inputs.rows());
  for (std::size_t i = 0; i < out.size(); ++i) {
    RecordedHandoff& r = out[i];
    r.tick = tick[i];
    r.now_ns = now[i];
    TargetHandoff& h = r.handoff;
    h.capture_ns = capture[i];
    h.frame_index = frame[i];
    for (int row = 0; row < 3; ++row) {
      for (int k = 0; k < 3; ++k) h.X_WF.linear()(row, k) = X[static_cast<std::size_t>(3 * row + k)][i];
    }
    for (int k = 0; k < 3; ++k) h.X_WF.translation()[k] = X[static_cast<std::size_t>(9 + k)][i];
    for (std::size_t hand = 0; hand < control::kNumHands; ++hand) {
      h.has_track[hand] = hands[hand].has[i] != 0;
      perception::TargetTrack& t = h.tracks[hand];
      t.id = static_cast<int>(hands[hand].id[i]);
      t.hand = ToDatasetsHand(control::kHands[hand]);
      t.initialized = hands[hand].initialized[i] != 0;
      t.t_ns = hands[hand].t_ns[i];
      for (int k = 0; k < 6; ++k) t.x[k] = hands[hand].x[static_cast<std::size_t>(k)][i];
      // An older file knows no sightings: its tracks count as sighted, as they were replayed then.
      t.visible = hands[hand].visible.empty() || hands[hand].visible[i] != 0;
      if (!hands[hand].visible.empty()) {
        for (int k = 0; k < kCovarianceColumns; ++k) t.P(k / 6, k % 6) = hands[hand].P[static_cast<std::size_t>(k)][i];
      }
    }
  }
  return out;
}

}  // namespace pointguard::app
