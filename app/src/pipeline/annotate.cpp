#include "pointguard/app/pipeline/annotate.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "pointguard/app/plot/figure.h"
#include "pointguard/app/plot/overlay.h"
#include "pointguard/robot_sim/head_rig.h"

namespace pointguard::app {
namespace {

constexpr double kNearM = 0.05;  // points nearer than this to a camera are not drawn [m]

std::optional<cv::Point2d> ToPixel(const calibration::CameraModel& camera, const Eigen::Isometry3d& X_CW,
                                   const Eigen::Vector3d& p_W, const cv::Point2d& offset) {
  const Eigen::Vector3d p_C = X_CW * p_W;
  if (p_C.z() < kNearM) return std::nullopt;
  const std::optional<Eigen::Vector2d> uv = camera.Project(p_C);
  if (!uv) return std::nullopt;
  return cv::Point2d(uv->x() + offset.x, uv->y() + offset.y);
}

}  // namespace

cv::Mat AnnotateStereoFrame(const control::RobotModel& model, const AnnotationInput& in) {
  StereoFrameAnnotator annotator(model);
  return annotator.Annotate(in);
}

const cv::Mat& StereoFrameAnnotator::Annotate(const AnnotationInput& in) {
  cv::Mat& image = image_;
  SideBySideInto(in.frame->left, in.frame->right, image);
  const PerceptionResult& result = *in.result;
  const Eigen::Isometry3d X_WC1 = result.X_WC0 * in.rig->X_C0C1();
  const std::array<Eigen::Isometry3d, 2> X_CW = {result.X_WC0.inverse(), X_WC1.inverse()};
  const std::array<const calibration::CameraModel*, 2> cameras = {&in.rig->cam0, &in.rig->cam1};
  // Each eye draws into its own half only (OpenCV clips to a sub-image), so a capsule or gaze
  // line leaving one eye's view never spills into the other's.
  const cv::Point2d right_offset = RightImageOffset(in.frame->left);
  const std::array<cv::Rect, 2> halves = {cv::Rect(0, 0, in.frame->left.cols, image.rows),
                                          cv::Rect(static_cast<int>(right_offset.x), 0,
                                                   image.cols - static_cast<int>(right_offset.x), image.rows)};
  const cv::Point2d offset(0, 0);
  const Eigen::Vector3d p_W_camera = 0.5 * (result.X_WC0.translation() + X_WC1.translation());

  // The robot's capsules and spheres, as the controller models them (the head holds the cameras).
  const std::vector<robot_sim::Occluder> body = robot_sim::RobotOccluders(model_, *in.robot);
  const Eigen::Isometry3d& X_WB = in.robot->X_WB();
  // Capsules are drawn translucent, so the tags stay visible: into a layer that holds a copy
  // of the image only where they are drawn, which is blended back over just that rectangle.
  layer_.create(image.size(), image.type());
  struct Stroke {
    cv::Point2d a, b;
    int thickness;
  };
  std::array<std::vector<Stroke>, 2> strokes;  // per eye: each capsule's axis and width
  for (int e = 0; e < 2; ++e) {
    cv::Rect drawn;  // in the eye's half
    const double f = cameras[e]->fu;
    for (const robot_sim::Occluder& o : body) {
      const Eigen::Vector3d a = X_WB * o.p_BA, b = X_WB * o.p_BB;
      const auto pa = ToPixel(*cameras[e], X_CW[e], a, offset);
      const auto pb = ToPixel(*cameras[e], X_CW[e], b, offset);
      if (!pa || !pb) continue;
      const double depth = (X_CW[e] * (0.5 * (a + b))).z();
      const int thickness = std::max(1, static_cast<int>(std::lround(2 * o.radius * f / depth)));
      strokes[e].push_back({*pa, *pb, thickness});
      // The stroke's extent: half its width, round caps and the anti-aliased fringe.
      const double reach = 0.5 * thickness + 3.0;
      const auto clamp = [](double v) { return std::clamp(v, -1e6, 1e6); };
      const cv::Point lo(static_cast<int>(std::floor(clamp(std::min(pa->x, pb->x) - reach))),
                         static_cast<int>(std::floor(clamp(std::min(pa->y, pb->y) - reach))));
      const cv::Point hi(static_cast<int>(std::ceil(clamp(std::max(pa->x, pb->x) + reach))),
                         static_cast<int>(std::ceil(clamp(std::max(pa->y, pb->y) + reach))));
      drawn |= cv::Rect(lo, hi) & cv::Rect(0, 0, halves[e].width, halves[e].height);
    }
    if (drawn.empty()) continue;
    const cv::Rect region = drawn + halves[e].tl();
    image(region).copyTo(layer_(region));
    cv::Mat eye_layer = layer_(halves[e]);  // drawn as before: OpenCV clips to the eye's half
    for (const Stroke& s : strokes[e]) cv::line(eye_layer, s.a, s.b, kSkyBlue, s.thickness, cv::LINE_AA);
    cv::Mat blended = image(region);
    cv::addWeighted(layer_(region), 0.3, blended, 0.7, 0, blended);
  }

  for (int e = 0; e < 2; ++e) {
    cv::Mat eye = image(halves[e]);
    for (const Stroke& s : strokes[e]) DrawPolyline(eye, {s.a, s.b}, kSkyBlue, 1);
    // Detections: the refined corners of every id this eye decoded.
    for (const perception::TagSighting& s : result.detection.sightings) {
      if (!s.seen[static_cast<std::size_t>(e)]) continue;
      std::vector<cv::Point2d> corners;
      for (const Eigen::Vector2d& c : s.corners_px[static_cast<std::size_t>(e)]) corners.emplace_back(c.x(), c.y());
      DrawPolyline(eye, corners, kGreen, 2, true);
    }
    // Tracked targets and the gaze lines to them.
    for (std::size_t h = 0; h < 2; ++h) {
      if (!result.handoff.has_track[h]) continue;
      const perception::TargetTrack& track = result.handoff.tracks[h];
      if (!track.initialized) continue;
      const Eigen::Vector3d p_W = result.handoff.X_WF * Eigen::Vector3d(track.x.head<3>());
      std::vector<cv::Point2d> line;
      for (int k = 1; k <= 16; ++k) {
        const auto p = ToPixel(*cameras[e], X_CW[e], p_W_camera + (k / 16.0) * (p_W - p_W_camera), offset);
        if (p) line.push_back(*p);
      }
      DrawPolyline(eye, line, in.gaze_on[h] ? kPurple : kGrey, in.gaze_on[h] ? 2 : 1);
      if (const auto p = ToPixel(*cameras[e], X_CW[e], p_W, offset)) {
        DrawPoints(eye, {*p}, in.hidden[h] ? kVermillion : kOrange, 6);
      }
    }
  }
  DrawLabel(image, in.status, cv::Point2d(8, 8));
  return image_;
}

}  // namespace pointguard::app
