#include "pointguard/perception/track_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "pointguard/perception/frame_source.h"

namespace pointguard::perception {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double rank = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (rank - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double Rms(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

struct TargetAccumulator {
  std::vector<double> errors, depth_ratios, sighting_errors, coasting_errors;
};

constexpr std::size_t kMaxDropMessages = 20;
constexpr double kOutlierM = 0.05;

}  // namespace

nlohmann::json ToJson(const TrackSummary& s) {
  nlohmann::json targets = nlohmann::json::array();
  auto optional = [](const std::optional<double>& v) -> nlohmann::json {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  for (const TargetTrackSummary& t : s.targets) {
    targets.push_back({{"id", t.id},
                       {"hand", datasets::HandName(t.hand)},
                       {"fully_visible_frames", t.fully_visible},
                       {"triangulated_visible_frames", t.triangulated_visible},
                       {"detection_rate", t.detection_rate},
                       {"triangulated_frames", t.triangulated},
                       {"one_eye_only_frames", t.one_eye_only},
                       {"rejected_frames", t.rejected},
                       {"lost_frames", t.lost_frames},
                       {"rows", t.rows},
                       {"coasting_rows", t.coasting_rows},
                       {"rmse_m", optional(t.rmse_m)},
                       {"p95_m", optional(t.p95_m)},
                       {"rmse_depth_ratio", optional(t.rmse_depth_ratio)},
                       {"coasting_rmse_m", optional(t.coasting_rmse_m)},
                       {"coasting_max_error_m", optional(t.coasting_max_error_m)},
                       {"unflagged_far_rows", t.unflagged_far_rows},
                       {"sighting_rmse_m", optional(t.sighting_rmse_m)},
                       {"outliers", t.outliers}});
  }
  return {{"dataset", s.dataset},
          {"frames", s.frames},
          {"dropped_frames", s.dropped},
          {"out_of_order_frames", s.out_of_order},
          {"full_frame_searches", s.full_frame_searches},
          {"drop_messages", s.drop_messages},
          {"targets", std::move(targets)},
          {"decode_ms", {{"median", s.decode_ms_median}, {"p99", s.decode_ms_p99}}},
          {"processing_ms", {{"median", s.processing_ms_median}, {"p99", s.processing_ms_p99}}},
          {"wall_s", s.wall_s},
          {"dataset_s", s.dataset_s},
          {"real_time_factor", s.real_time_factor}};
}

TrackSummary RunTrack(const TrackOptions& options, std::ostream& log,
                      const std::function<void(std::size_t, std::size_t)>& progress) {
  const Clock::time_point start = Clock::now();
  DatasetFrameSource source(options.dataset);
  const datasets::EurocReader& reader = source.reader();
  if (!reader.targets()) {
    throw std::runtime_error((reader.root() / "targets0" / "sensor.yaml").string() +
                             ": missing: `track` needs the targets' tag family, size and ids");
  }
  const datasets::TargetsDescription& targets = *reader.targets();
  TargetPerception perception(reader.rig(), targets, options.settings);

  std::filesystem::create_directories(options.out);
  const std::filesystem::path csv_path = options.out / "targets.csv";
  std::ofstream csv(csv_path);
  if (!csv) throw std::runtime_error(csv_path.string() + ": cannot be written");
  csv << "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]\n";
  csv.precision(9);
  // Beside targets.csv (whose columns stay the ground truth's): how each row came about.
  const std::filesystem::path state_path = options.out / "targets_state.csv";
  std::ofstream state_csv(state_path);
  if (!state_csv) throw std::runtime_error(state_path.string() + ": cannot be written");
  state_csv << "#timestamp [ns],id,state,predicted,position_sigma [m]\n";
  state_csv.precision(6);

  TrackSummary summary;
  summary.dataset = options.dataset.string();
  for (const datasets::TargetSpec& spec : targets.targets) {
    TargetTrackSummary t;
    t.id = spec.id;
    t.hand = spec.hand;
    summary.targets.push_back(t);
  }
  std::vector<TargetAccumulator> acc(targets.targets.size());
  std::vector<double> decode_ms, processing_ms;
  const Eigen::Isometry3d X_C0B = reader.rig().X_BC0.inverse();
  const bool has_corner_truth = !reader.corner_truth().empty();
  const std::size_t total = reader.size();

  datasets::StereoFrame frame;
  std::size_t done = 0;
  for (;;) {
    const Clock::time_point t0 = Clock::now();
    const FrameStatus status = source.Next(frame);
    const Clock::time_point t1 = Clock::now();
    if (status == FrameStatus::kEnd) break;
    ++done;
    if (progress) progress(done, total);
    if (status == FrameStatus::kDropped) {
      log << "pointguard track: warning: frame dropped: " << source.last_error() << '\n';
      if (summary.drop_messages.size() < kMaxDropMessages) {
        summary.drop_messages.push_back(source.last_error());
      }
      continue;
    }
    decode_ms.push_back(Ms(t1 - t0));
    const PerceptionFrame& result = perception.Process(frame);
    processing_ms.push_back(Ms(Clock::now() - t1));
    if (result.update == UpdateStatus::kOutOfOrder) {
      ++summary.out_of_order;
      log << "pointguard track: warning: frame " << frame.index << " at " << frame.t_ns
          << " ns is not after its predecessor; ignored\n";
      continue;
    }
    ++summary.frames;
    if (result.detection.full_frame) ++summary.full_frame_searches;

    const auto truth = reader.TruthAt(frame.t_ns);
    const auto corners = reader.CornersAt(frame.t_ns);
    for (std::size_t i = 0; i < targets.targets.size(); ++i) {
      TargetTrackSummary& t = summary.targets[i];
      const TrackedTarget& tracked = result.targets[i];
      const TagSighting* sighting = result.detection.Find(t.id);
      const bool triangulated = sighting && sighting->status == SightingStatus::kTriangulated;
      if (triangulated) ++t.triangulated;
      if (sighting && !triangulated) {
        const bool one_eye = sighting->status == SightingStatus::kLeftOnly ||
                             sighting->status == SightingStatus::kRightOnly;
        ++(one_eye ? t.one_eye_only : t.rejected);
      }
      bool fully_visible = !has_corner_truth;
      if (has_corner_truth) {
        int visible_eyes = 0;
        for (const datasets::CornerTruth& c : corners) {
          if (c.id == t.id && c.visibility == datasets::Visibility::kVisible) ++visible_eyes;
        }
        fully_visible = visible_eyes == 2;
      }
      if (fully_visible) {
        ++t.fully_visible;
        if (triangulated) ++t.triangulated_visible;
      }
      if (tracked.state == TrackState::kLost) ++t.lost_frames;
      const datasets::TargetPoint* truth_point = nullptr;
      for (const datasets::TargetPoint& p : truth) {
        if (p.id == t.id) truth_point = &p;
      }
      if (triangulated && truth_point != nullptr) {
        const double e = (sighting->p_BT - truth_point->p_BT).norm();
        acc[i].sighting_errors.push_back(e);
        if (e > kOutlierM) ++t.outliers;
      }
      if (tracked.state == TrackState::kLost) continue;
      csv << frame.t_ns << ',' << t.id << ',' << tracked.p_BT.x() << ',' << tracked.p_BT.y() << ','
          << tracked.p_BT.z() << '\n';
      state_csv << frame.t_ns << ',' << t.id << ',' << TrackStateName(tracked.state) << ','
                << (tracked.visible ? 0 : 1) << ',' << tracked.position_sigma_m << '\n';
      ++t.rows;
      if (!tracked.visible) ++t.coasting_rows;
      if (truth_point != nullptr) {
        const double e = (tracked.p_BT - truth_point->p_BT).norm();
        if (tracked.visible) {
          acc[i].errors.push_back(e);
          acc[i].depth_ratios.push_back(e / std::max(1e-3, (X_C0B * truth_point->p_BT).z()));
          if (e > kOutlierM) ++t.unflagged_far_rows;
        } else {
          acc[i].coasting_errors.push_back(e);
          t.coasting_max_error_m = std::max(t.coasting_max_error_m.value_or(0.0), e);
        }
      }
    }
  }
  summary.dropped = source.dropped();
  for (std::size_t i = 0; i < summary.targets.size(); ++i) {
    TargetTrackSummary& t = summary.targets[i];
    t.detection_rate = t.fully_visible > 0 ? static_cast<double>(t.triangulated_visible) /
                                                 static_cast<double>(t.fully_visible)
                                           : 0.0;
    if (!acc[i].errors.empty()) {
      t.rmse_m = Rms(acc[i].errors);
      t.p95_m = Percentile(acc[i].errors, 0.95);
      t.rmse_depth_ratio = Rms(acc[i].depth_ratios);
    }
    if (!acc[i].sighting_errors.empty()) t.sighting_rmse_m = Rms(acc[i].sighting_errors);
    if (!acc[i].coasting_errors.empty()) t.coasting_rmse_m = Rms(acc[i].coasting_errors);
  }
  summary.decode_ms_median = Percentile(decode_ms, 0.5);
  summary.decode_ms_p99 = Percentile(decode_ms, 0.99);
  summary.processing_ms_median = Percentile(processing_ms, 0.5);
  summary.processing_ms_p99 = Percentile(processing_ms, 0.99);
  const auto& stamps = reader.timestamps_ns();
  if (stamps.size() > 1) {
    // n frames at rate r span n / r seconds of real time.
    summary.dataset_s = static_cast<double>(stamps.back() - stamps.front()) * 1e-9 *
                        static_cast<double>(stamps.size()) / static_cast<double>(stamps.size() - 1);
  }
  csv.close();
  if (!csv) throw std::runtime_error(csv_path.string() + ": write failed");
  state_csv.close();
  if (!state_csv) throw std::runtime_error(state_path.string() + ": write failed");
  summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  summary.real_time_factor = summary.wall_s > 0 ? summary.dataset_s / summary.wall_s : 0;
  const std::filesystem::path json_path = options.out / "summary.json";
  std::ofstream json(json_path);
  json << ToJson(summary).dump(2) << '\n';
  if (!json) throw std::runtime_error(json_path.string() + ": cannot be written");
  return summary;
}

}  // namespace pointguard::perception
