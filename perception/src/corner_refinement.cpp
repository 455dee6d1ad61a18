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

struct Sample {
  Eigen::Vector2d xy;  // normalised coordinates of the pixel centre
  double value;        // grey level
};

// Pixels within `half_width_px` of the pixel-space segment a-b, away from its ends by
// `end_margin_px`; thinned to about `max_samples` (every stride-th pixel diagonal).
void CollectBand(const cv::Mat& grey, const calibration::CameraModel& camera,
                 const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_width_px,
                 double end_margin_px, int max_samples, std::vector<Sample>& band) {
  band.clear();
  const Eigen::Vector2d d = b - a;
  const double length = d.norm();
  if (length <= 2 * end_margin_px) return;
  const double area = (length - 2 * end_margin_px) * 2 * half_width_px;
  const int stride = std::max(1, static_cast<int>(std::ceil(area / std::max(1, max_samples))));
  const Eigen::Vector2d u = d / length, n(-u.y(), u.x());
  const double reach = half_width_px + 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - reach)));
  const int x1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - reach)));
  const int y1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + reach)));
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      if ((x + y) % stride != 0) continue;
      const Eigen::Vector2d q(x - a.x(), y - a.y());
      const double along = q.dot(u), across = q.dot(n);
      if (std::abs(across) > half_width_px || along < end_margin_px ||
          along > length - end_margin_px) {
        continue;
      }
      band.push_back({camera.PixelToNormalized(Eigen::Vector2d(x, y)), double(row[x])});
    }
  }
}

// The edge model at the pixels of a band: the cost and, when asked, the normal equations.
// theta = (angle, rho, dark, contrast, blur): I = dark + contrast * S((n . x - rho) * f / blur)
// with S the logistic step 1 / (1 + exp(-z)): symmetric about z = 0, like any blurred edge,
// so the fitted line is unbiased, and one exp per pixel.
using EdgeParams = Eigen::Matrix<double, 5, 1>;

double EvaluateEdge(const std::vector<Sample>& band, double f_px, const EdgeParams& p,
                    Eigen::Matrix<double, 5, 5>& JtJ, EdgeParams& Jtr) {
  const Eigen::Vector2d n(std::cos(p(0)), std::sin(p(0))), dn(-n.y(), n.x());
  const double k = f_px / p(4);
  double cost = 0;
  JtJ.setZero();
  Jtr.setZero();
  for (const Sample& s : band) {
    const double z = (n.dot(s.xy) - p(1)) * k;
    const double S = 1.0 / (1.0 + std::exp(-z));
    const double r = p(2) + p(3) * S - s.value;
    const double dm_dz = p(3) * S * (1.0 - S);
    EdgeParams J;
    J << dm_dz * dn.dot(s.xy) * k, -dm_dz * k, 1.0, S, -dm_dz * z / p(4);
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J);
    Jtr += J * r;
    cost += r * r;
  }
  JtJ = JtJ.selfadjointView<Eigen::Lower>();
  return cost;
}

// Levenberg-Marquardt fit of the edge model to the band, starting at `line`. Returns false
// when the band holds no clear edge.
bool FitEdge(const std::vector<Sample>& band, double f_px, Line& line, double& rms) {
  if (band.size() < 12) return false;
  // Start: dark and light from the two sides of the start line.
  double sum_neg = 0, sum_pos = 0;
  int n_neg = 0, n_pos = 0;
  for (const Sample& s : band) {
    if (line.n().dot(s.xy) < line.rho) {
      sum_neg += s.value;
      ++n_neg;
    } else {
      sum_pos += s.value;
      ++n_pos;
    }
  }
  if (n_neg < 4 || n_pos < 4) return false;
  constexpr double kMinContrast = 10;  // grey levels
  EdgeParams theta(line.angle, line.rho, sum_neg / n_neg, sum_pos / n_pos - sum_neg / n_neg, 0.6);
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
    EdgeParams candidate = theta + step;
    candidate(4) = std::clamp(candidate(4), 0.1, 4.0);
    const double candidate_cost = EvaluateEdge(band, f_px, candidate, JtJ_next, Jtr_next);
    if (candidate_cost < cost) {
      // Converged when the edge moves less than a thousandth of a pixel.
      const bool converged = std::abs(step(1)) * f_px < 1e-3 &&
                             std::abs(step(0)) * f_px * 50 < 1e-3;
      theta = candidate;
      cost = candidate_cost;
      JtJ = JtJ_next;
      Jtr = Jtr_next;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (converged) break;
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  if (std::abs(theta(3)) < kMinContrast) return false;
  line.angle = theta(0);
  line.rho = theta(1);
  rms = std::sqrt(cost / static_cast<double>(band.size()));
  return true;
}

}  // namespace

RefinedCorners RefineTagCorners(const cv::Mat& grey, const calibration::CameraModel& camera,
                                const Corners2d& corners_px, int cells_across_border,
                                const CornerRefinementSettings& settings) {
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

  std::vector<Sample> band;
  band.reserve(512);
  Corners2d px = corners_px;
  std::array<Line, 4> lines;
  for (int pass = 0; pass < settings.passes; ++pass) {
    int fitted = 0;
    double sum_sq = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& a = px[k];
      const Eigen::Vector2d& b = px[(k + 1) % 4];
      lines[k] = LineThrough(camera.PixelToNormalized(a), camera.PixelToNormalized(b));
      CollectBand(grey, camera, a, b, half_width, half_width + 1.0,
                  settings.max_samples_per_edge, band);
      double rms = 0;
      Line fitted_line = lines[k];
      if (FitEdge(band, f_px, fitted_line, rms)) {
        lines[k] = fitted_line;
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

}  // namespace pointguard::perception
