#include "pointguard/perception/range_report.h"

#include <apriltag/apriltag.h>
#include <apriltag/common/zarray.h>
#include <apriltag/tag36h11.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "pointguard/datasets/euroc_dataset.h"

namespace pointguard::perception {
namespace {

// libapriltag as its own demo runs it: apriltag_detector_create()'s defaults, tag36h11.
class PlainDetector {
 public:
  explicit PlainDetector(float quad_decimate)
      : family_(tag36h11_create()), detector_(apriltag_detector_create()) {
    apriltag_detector_add_family(detector_, family_);
    detector_->quad_decimate = quad_decimate;
  }
  ~PlainDetector() {
    apriltag_detector_destroy(detector_);
    tag36h11_destroy(family_);
  }
  PlainDetector(const PlainDetector&) = delete;
  PlainDetector& operator=(const PlainDetector&) = delete;

  // id -> tag centre [px] (the first decode of each id).
  std::map<int, Eigen::Vector2d> Detect(const cv::Mat& grey) {
    image_u8_t image{.width = grey.cols, .height = grey.rows, .stride = static_cast<int32_t>(grey.step[0]),
                     .buf = grey.data};
    zarray_t* found = apriltag_detector_detect(detector_, &image);
    std::map<int, Eigen::Vector2d> centres;
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(found, i, &det);
      centres.emplace(det->id, Eigen::Vector2d(det->c[0], det->c[1]));
    }
    apriltag_detections_destroy(found);
    return centres;
  }

 private:
  apriltag_family_t* family_;
  apriltag_detector_t* detector_;
};

struct Errors {
  double sum_sq = 0;
  std::size_t n = 0;
  void Add(double e) {
    sum_sq += e * e;
    ++n;
  }
  double Rms() const { return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }
};

struct Accumulator {
  BandTarget t;
  Errors ours, d1, d2;
  double tag_px_sum = 0;
  std::size_t tag_px_n = 0;
};

}  // namespace

RangeReport MeasureRange(const std::filesystem::path& dataset, const TargetPerceptionSettings& settings,
                         double band_width_m) {
  datasets::EurocReader reader(dataset);
  if (!reader.targets()) {
    throw std::runtime_error((reader.root() / "targets0" / "sensor.yaml").string() + ": missing");
  }
  if (reader.ground_truth().empty()) {
    throw std::runtime_error((reader.root() / "targets0" / "data.csv").string() +
                             ": missing or empty: the range report needs the ground truth");
  }
  const datasets::TargetsDescription& targets = *reader.targets();
  if (targets.tag_family != "tag36h11") {
    throw std::runtime_error((reader.root() / "targets0" / "sensor.yaml").string() + ": tag_family: '" +
                             targets.tag_family + "': the range report compares tag36h11 only");
  }
  const calibration::StereoRig& rig = reader.rig();
  const Eigen::Isometry3d X_C0B = rig.X_BC0.inverse();
  const Eigen::Isometry3d X_C0C1 = rig.X_C0C1();
  TargetPerception perception(rig, targets, settings);
  PlainDetector plain1(1.0f), plain2(2.0f);
  std::map<long, std::vector<Accumulator>> bands;

  // The plain detector's estimate: the two centres' rays triangulated, in B.
  auto triangulate = [&](const Eigen::Vector2d& uv0, const Eigen::Vector2d& uv1) -> std::optional<Eigen::Vector3d> {
    const auto p_C0 = calibration::TriangulateNormalized(X_C0C1, rig.cam0.PixelToNormalized(uv0),
                                                         rig.cam1.PixelToNormalized(uv1));
    if (!p_C0) return std::nullopt;
    return rig.X_BC0 * *p_C0;
  };

  datasets::StereoFrame frame;
  while (reader.Next(frame)) {
    const PerceptionFrame& result = perception.Process(frame);
    const auto l1 = plain1.Detect(frame.left), r1 = plain1.Detect(frame.right);
    const auto l2 = plain2.Detect(frame.left), r2 = plain2.Detect(frame.right);
    const auto truth = reader.TruthAt(frame.t_ns);
    const auto corners = reader.CornersAt(frame.t_ns);
    for (std::size_t i = 0; i < targets.targets.size(); ++i) {
      const int id = targets.targets[i].id;
      const datasets::TargetPoint* truth_point = nullptr;
      for (const datasets::TargetPoint& p : truth) {
        if (p.id == id) truth_point = &p;
      }
      if (truth_point == nullptr) continue;
      const double depth = (X_C0B * truth_point->p_BT).z();
      const long band = std::lround(depth / band_width_m);
      std::vector<Accumulator>& acc_band = bands[band];
      acc_band.resize(targets.targets.size());
      Accumulator& acc = acc_band[i];
      ++acc.t.frames;
      for (const datasets::CornerTruth& c : corners) {
        if (c.id != id || c.camera != 0) continue;
        acc.tag_px_sum += 0.5 * ((c.corners_px[1] - c.corners_px[0]).norm() + (c.corners_px[2] - c.corners_px[3]).norm());
        ++acc.tag_px_n;
      }
      auto plain = [&](const std::map<int, Eigen::Vector2d>& l, const std::map<int, Eigen::Vector2d>& r,
                       std::size_t& count, Errors& errors) {
        const auto a = l.find(id), b = r.find(id);
        if (a == l.end() || b == r.end()) return false;
        ++count;
        if (const auto p_BT = triangulate(a->second, b->second)) {
          errors.Add((*p_BT - truth_point->p_BT).norm() / depth);
        }
        return true;
      };
      const bool d1 = plain(l1, r1, acc.t.plain_d1, acc.d1);
      plain(l2, r2, acc.t.plain_d2, acc.d2);
      const TagSighting* s = result.detection.Find(id);
      if (s != nullptr && s->status == SightingStatus::kTriangulated) {
        ++acc.t.ours;
        if (d1) ++acc.t.ours_where_d1;
        acc.ours.Add((result.targets[i].p_BT - truth_point->p_BT).norm() / depth);
      }
    }
  }
  RangeReport report;
  report.band_width_m = band_width_m;
  for (auto& [band, accs] : bands) {
    DistanceBand out;
    out.depth_m = static_cast<double>(band) * band_width_m;
    for (Accumulator& acc : accs) {
      acc.t.ours_rel_rmse = acc.ours.Rms();
      acc.t.d1_rel_rmse = acc.d1.Rms();
      acc.t.d2_rel_rmse = acc.d2.Rms();
      acc.t.tag_px = acc.tag_px_n > 0 ? acc.tag_px_sum / static_cast<double>(acc.tag_px_n) : 0.0;
      out.targets.push_back(acc.t);
    }
    report.bands.push_back(std::move(out));
  }
  return report;
}

void PrintRangeReport(const RangeReport& report, std::ostream& out) {
  out << "| depth [m] | target | tag [px] | frames | libapriltag d2 | libapriltag d1 | pointguard | "
         "pointguard where d1 | rel RMSE d2 | rel RMSE d1 | rel RMSE pointguard |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const DistanceBand& band : report.bands) {
    for (std::size_t i = 0; i < band.targets.size(); ++i) {
      const BandTarget& t = band.targets[i];
      if (t.frames == 0) continue;
      auto pct = [&](std::size_t n, std::size_t of) {
        return of > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0;
      };
      // An error over no detections is not 0: it is absent.
      auto rel = [](std::size_t n, double rmse) {
        char cell[32];
        if (n == 0) return std::string("-");
        std::snprintf(cell, sizeof cell, "%.3f %%", 100 * rmse);
        return std::string(cell);
      };
      std::snprintf(line, sizeof line, "| %.2f | %zu | %.1f | %zu | %.0f %% | %.0f %% | %.0f %% | %zu/%zu | %s | %s | %s |\n",
                    band.depth_m, i, t.tag_px, t.frames, pct(t.plain_d2, t.frames), pct(t.plain_d1, t.frames),
                    pct(t.ours, t.frames), t.ours_where_d1, t.plain_d1, rel(t.plain_d2, t.d2_rel_rmse).c_str(),
                    rel(t.plain_d1, t.d1_rel_rmse).c_str(), rel(t.ours, t.ours_rel_rmse).c_str());
      out << line;
    }
  }
}

}  // namespace pointguard::perception
