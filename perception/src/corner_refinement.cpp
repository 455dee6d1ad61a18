#include "pointguard/perception/corner_refinement.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace pointguard::perception {
namespace {

// A line n . x = rho in normalised coordinates, n = (cos angle, sin angle).
struct Line {
  double angle = 0;
  double rho = 0;
  Eigen::Vector2d n() const { return {std::cos(angle), std::sin(angle)}; }
};

Line LineThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  Line line;
  line.angle = std::atan2(d.x(), -d.y());  // n = (-d.y, d.x)
  line.rho = line.n().dot(a);
  return line;
}

std::optional<Eigen::Vector2d> Intersect(const Line& l0, const Line& l1) {
  Eigen::Matrix2d A;
  A.row(0) = l0.n().transpose();
  A.row(1) = l1.n().transpose();
  const double det = A.determinant();
  if (std::abs(det) < 1e-6) return std::nullopt;  // edges closer than ~0.06 degree to parallel
  return A.inverse() * Eigen::Vector2d(l0.rho, l1.rho);
}

struct EdgeSample {
  double x, y;  // normalised coordinates of the pixel centre
  double value;  // grey level
};

// The interval of x (as reals) where lo <= c * x + d <= hi, intersected with [x_lo, x_hi].
void ClipSlab(double c, double d, double lo, double hi, double& x_lo, double& x_hi) {
  if (std::abs(c) < 1e-12) {
    if (d < lo || d > hi) x_hi = x_lo - 1;  // empty
    return;
  }
  double a = (lo - d) / c, b = (hi - d) / c;
  if (a > b) std::swap(a, b);
  x_lo = std::max(x_lo, a);
  x_hi = std::min(x_hi, b);
}

// Pixels within `half_width_px` of the pixel-space segment a-b, away from its ends by
// `end_margin_px`; thinned to about `max_samples` (every stride-th pixel diagonal). Each row's
// run of band pixels is found from the two slabs, so no pixel outside the band is visited.
template <typename ToNormalized>
void CollectBand(const cv::Mat& grey, const ToNormalized& to_normalized, const Eigen::Vector2d& a,
                 const Eigen::Vector2d& b, double half_width_px, double end_margin_px,
                 int max_samples, std::vector<EdgeSample>& band) {
  band.clear();
  const Eigen::Vector2d d = b - a;
  const double length = d.norm();
  if (length <= 2 * end_margin_px) return;
  const double area = (length - 2 * end_margin_px) * 2 * half_width_px;
  const int stride = std::max(1, static_cast<int>(std::ceil(area / std::max(1, max_samples))));
  const Eigen::Vector2d u = d / length, n(-u.y(), u.x());
  const double reach = half_width_px + 1;
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - reach)));
  const int y1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + reach)));
  for (int y = y0; y <= y1; ++y) {
    const double dy = y - a.y();
    // |n . (p - a)| <= half_width and end_margin <= u . (p - a) <= length - end_margin.
    double x_lo = 0, x_hi = grey.cols - 1;
    ClipSlab(n.x(), n.y() * dy - n.x() * a.x(), -half_width_px, half_width_px, x_lo, x_hi);
    ClipSlab(u.x(), u.y() * dy - u.x() * a.x(), end_margin_px, length - end_margin_px, x_lo, x_hi);
    if (x_lo > x_hi) continue;
    int x = static_cast<int>(std::ceil(x_lo));
    const int x_end = static_cast<int>(std::floor(x_hi));
    x += (stride - (x + y) % stride) % stride;
    const uint8_t* row = grey.ptr<uint8_t>(y);
    for (; x <= x_end; x += stride) {
      const Eigen::Vector2d xy = to_normalized(x, y);
      band.push_back({xy.x(), xy.y(), double(row[x])});
    }
  }
}

// The edge model at the pixels of a band: the cost and the normal equations.
// theta = (angle, rho, dark, contrast, blur): I = dark + contrast * S((n . x - rho) * f / blur)
// with S the logistic step 1 / (1 + exp(-z)): symmetric about z = 0, like any blurred edge,
// so the fitted line is unbiased, and one exp per pixel.
using EdgeParams = Eigen::Matrix<double, 5, 1>;

double EvaluateEdge(const std::vector<EdgeSample>& band, double f_px, const EdgeParams& p,
                    Eigen::Matrix<double, 5, 5>& JtJ, EdgeParams& Jtr) {
  const double c = std::cos(p(0)), s = std::sin(p(0));
  const double rho = p(1), dark = p(2), contrast = p(3), k = f_px / p(4), inv_blur = 1.0 / p(4);
  // The upper triangle of J^T J, J^T r and the cost, accumulated in scalars (J(2) == 1).
  double h00 = 0, h01 = 0, h02 = 0, h03 = 0, h04 = 0, h11 = 0, h12 = 0, h13 = 0, h14 = 0;
  double h22 = 0, h23 = 0, h24 = 0, h33 = 0, h34 = 0, h44 = 0;
  double g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0, cost = 0;
  for (const EdgeSample& q : band) {
    const double z = (c * q.x + s * q.y - rho) * k;
    const double S = 1.0 / (1.0 + std::exp(-z));
    const double r = dark + contrast * S - q.value;
    const double dm_dz = contrast * S * (1.0 - S);
    const double j0 = dm_dz * (c * q.y - s * q.x) * k, j1 = -dm_dz * k, j3 = S;
    const double j4 = -dm_dz * z * inv_blur;
    h00 += j0 * j0; h01 += j0 * j1; h02 += j0; h03 += j0 * j3; h04 += j0 * j4;
    h11 += j1 * j1; h12 += j1; h13 += j1 * j3; h14 += j1 * j4;
    h22 += 1; h23 += j3; h24 += j4;
    h33 += j3 * j3; h34 += j3 * j4;
    h44 += j4 * j4;
    g0 += j0 * r; g1 += j1 * r; g2 += r; g3 += j3 * r; g4 += j4 * r;
    cost += r * r;
  }
  JtJ << h00, h01, h02, h03, h04,  //
      h01, h11, h12, h13, h14,     //
      h02, h12, h22, h23, h24,     //
      h03, h13, h23, h33, h34,     //
      h04, h14, h24, h34, h44;
  Jtr << g0, g1, g2, g3, g4;
  return cost;
}

// Levenberg-Marquardt fit of the edge model to the band. `theta` holds the start: either
// only the line (angle, rho), when `warm` is false and dark, contrast and blur are estimated
// here, or a whole previous fit of the same edge. Returns false when the band holds no clear
// edge; otherwise theta is the fit and rms its residual [grey levels].
bool FitEdge(const std::vector<EdgeSample>& band, double f_px, bool warm, EdgeParams& theta,
             double& rms) {
  if (band.size() < 12) return false;
  constexpr double kMinContrast = 10;  // grey levels
  if (!warm) {
    // Dark and light from the two sides of the start line.
    const double c = std::cos(theta(0)), s = std::sin(theta(0));
    double sum_neg = 0, sum_pos = 0;
    int n_neg = 0, n_pos = 0;
    for (const EdgeSample& q : band) {
      if (c * q.x + s * q.y < theta(1)) {
        sum_neg += q.value;
        ++n_neg;
      } else {
        sum_pos += q.value;
        ++n_pos;
      }
    }
    if (n_neg < 4 || n_pos < 4) return false;
    theta(2) = sum_neg / n_neg;
    theta(3) = sum_pos / n_pos - sum_neg / n_neg;
    theta(4) = 0.6;
  }
  if (std::abs(theta(3)) < kMinContrast) return false;
  Eigen::Matrix<double, 5, 5> JtJ, JtJ_next;
  EdgeParams Jtr, Jtr_next;
  double cost = EvaluateEdge(band, f_px, theta, JtJ, Jtr);
  double lambda = 1e-3;
  constexpr int kMaxIterations = 12;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    Eigen::Matrix<double, 5, 5> A = JtJ;
    A.diagonal() *= 1 + lambda;
    const EdgeParams step = -A.ldlt().solve(Jtr);
    if (!step.allFinite()) return false;
    // Converged when the (barely damped) step would move the edge less than a thousandth of
    // a pixel: at the optimum a further step only trades rounding noise.
    if (lambda < 1 && std::abs(step(1)) * f_px < 1e-3 && std::abs(step(0)) * f_px * 50 < 1e-3) {
      break;
    }
    EdgeParams candidate = theta + step;
    candidate(4) = std::clamp(candidate(4), 0.1, 4.0);
    const double candidate_cost = EvaluateEdge(band, f_px, candidate, JtJ_next, Jtr_next);
    if (candidate_cost < cost) {
      theta = candidate;
      cost = candidate_cost;
      JtJ = JtJ_next;
      Jtr = Jtr_next;
      lambda = std::max(lambda * 0.1, 1e-9);
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  if (std::abs(theta(3)) < kMinContrast) return false;
  rms = std::sqrt(cost / static_cast<double>(band.size()));
  return true;
}

template <typename ToNormalized>
RefinedCorners Refine(const cv::Mat& grey, const calibration::CameraModel& camera,
                      const ToNormalized& to_normalized, const Corners2d& corners_px,
                      int cells_across_border, const CornerRefinementSettings& settings) {
  RefinedCorners result;
  result.px = corners_px;
  for (int k = 0; k < 4; ++k) result.xy[k] = camera.PixelToNormalized(corners_px[k]);
  if (!settings.enabled || grey.empty() || grey.type() != CV_8UC1 || cells_across_border < 1) {
    return result;
  }
  const double f_px = std::sqrt(camera.fu * camera.fv);
  double perimeter = 0;
  for (int k = 0; k < 4; ++k) perimeter += (corners_px[(k + 1) % 4] - corners_px[k]).norm();
  const double cell_px = perimeter / 4 / cells_across_border;
  const double half_width =
      std::min(settings.max_half_width_px, settings.band_fraction * cell_px);
  if (half_width < settings.min_half_width_px) return result;

  std::vector<EdgeSample> band;
  band.reserve(512);
  Corners2d px = corners_px;
  std::array<Line, 4> lines;
  std::array<EdgeParams, 4> edges;
  std::array<bool, 4> fitted_before{false, false, false, false};
  for (int pass = 0; pass < settings.passes; ++pass) {
    int fitted = 0;
    double sum_sq = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& a = px[k];
      const Eigen::Vector2d& b = px[(k + 1) % 4];
      lines[k] = LineThrough(camera.PixelToNormalized(a), camera.PixelToNormalized(b));
      CollectBand(grey, to_normalized, a, b, half_width, half_width + 1.0,
                  settings.max_samples_per_edge, band);
      double rms = 0;
      // A later pass starts from this edge's previous fit (its line is the one through the
      // new corners): it converges in a step or two.
      EdgeParams theta = edges[k];
      if (!fitted_before[k]) theta.head<2>() << lines[k].angle, lines[k].rho;
      fitted_before[k] = FitEdge(band, f_px, fitted_before[k], theta, rms);
      if (fitted_before[k]) {
        edges[k] = theta;
        lines[k].angle = theta(0);
        lines[k].rho = theta(1);
        ++fitted;
        sum_sq += rms * rms;
      }
    }
    Corners2d xy, next_px;
    for (int k = 0; k < 4; ++k) {
      const std::optional<Eigen::Vector2d> corner = Intersect(lines[(k + 3) % 4], lines[k]);
      if (!corner) return result;
      xy[k] = *corner;
      next_px[k] = camera.NormalizedToPixel(*corner);
      if ((next_px[k] - corners_px[k]).norm() > settings.max_shift_px) return result;
    }
    result.xy = xy;
    result.px = next_px;
    result.refined_edges = fitted;
    result.edge_rms = fitted > 0 ? std::sqrt(sum_sq / fitted) : 0;
    px = next_px;
  }
  return result;
}

}  // namespace

UndistortedPixelMap::UndistortedPixelMap(const calibration::CameraModel& camera)
    : camera_(camera),
      tiles_x_((std::max(camera.width_px, 0) + kTile - 1) / kTile),
      xy_(2 * static_cast<std::size_t>(std::max(camera.width_px, 0)) *
          static_cast<std::size_t>(std::max(camera.height_px, 0))),
      ready_(static_cast<std::size_t>(tiles_x_) *
             static_cast<std::size_t>((std::max(camera.height_px, 0) + kTile - 1) / kTile)) {}

void UndistortedPixelMap::FillTile(int tile) {
  const int x0 = (tile % tiles_x_) * kTile, y0 = (tile / tiles_x_) * kTile;
  const int x1 = std::min(x0 + kTile, camera_.width_px), y1 = std::min(y0 + kTile, camera_.height_px);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const Eigen::Vector2d xy = camera_.PixelToNormalized(Eigen::Vector2d(x, y));
      float* out = &xy_[2 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_.width_px) +
                             static_cast<std::size_t>(x))];
      out[0] = static_cast<float>(xy.x());
      out[1] = static_cast<float>(xy.y());
    }
  }
  ready_[static_cast<std::size_t>(tile)] = 1;
}

RefinedCorners RefineTagCorners(const cv::Mat& grey, const calibration::CameraModel& camera,
                                const Corners2d& corners_px, int cells_across_border,
                                const CornerRefinementSettings& settings) {
  const auto direct = [&camera](int x, int y) {
    return camera.PixelToNormalized(Eigen::Vector2d(x, y));
  };
  return Refine(grey, camera, direct, corners_px, cells_across_border, settings);
}

RefinedCorners RefineTagCorners(const cv::Mat& grey, UndistortedPixelMap& map,
                                const Corners2d& corners_px, int cells_across_border,
                                const CornerRefinementSettings& settings) {
  const calibration::CameraModel& camera = map.camera();
  if (grey.cols != camera.width_px || grey.rows != camera.height_px) {
    return RefineTagCorners(grey, camera, corners_px, cells_across_border, settings);
  }
  const auto cached = [&map](int x, int y) { return map.At(x, y); };
  return Refine(grey, camera, cached, corners_px, cells_across_border, settings);
}

}  // namespace pointguard::perception
