#include "pointguard/perception/tag_template_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace pointguard::perception {
namespace {

constexpr int kMaxCells = 16;              // the largest supported bitmap (tag36h11: 10)
constexpr double kLogisticSlope = 1.702;   // S(1.702 t) is within 1 % of the normal CDF
constexpr double kMinSigmaCells = 0.05, kMaxSigmaCells = 3.0;
constexpr double kMinContrast = 10;        // grey levels

// theta = (g0..g7, dark, contrast, beyond, sigma); G = [g0 g1 g2; g3 g4 g5; g6 g7 1] maps
// preconditioned coordinates (xy - centre) / scale to cells, centred on the bitmap.
constexpr int kParams = 12;
using Params = Eigen::Matrix<double, kParams, 1>;
using Normal = Eigen::Matrix<double, kParams, kParams>;

struct Sample {
  double x, y;   // preconditioned undistorted coordinates of the pixel centre
  double value;  // grey level
};

// One axis of the blurred cells at coordinate t [cells]: g[i] is cell i's blurred indicator
// S(k (t - e_i)) - S(k (t - e_{i+1})), edges e_i = i - cells / 2, k = 1.702 / sigma. Cells
// outside [lo, hi) have g and its derivatives exactly 0 (both their edges saturated).
struct AxisSteps {
  std::array<double, kMaxCells> g, dg_dt, dg_ds;
  int lo = 0, hi = 0;
  double inside, dinside_dt, dinside_ds;  // the whole bitmap's: the sum over its cells
};

// `exp_k` = exp(k): the edges are one cell apart, so exp(-z) steps by that factor from edge to
// edge and each axis costs one exp, taken at the edge nearest t (going away from it, the factor
// only overflows to inf or underflows to 0, the logistic's exact limits there).
void EvaluateAxis(double t, double sigma, double exp_k, int cells, AxisSteps& out) {
  // Beyond |z| = 40 the logistic is 1 or 0 to double precision (exp(-40) ~ 4e-18).
  constexpr double kSaturated = 40;
  const double k = kLogisticSlope / sigma, half = 0.5 * cells;
  std::array<double, kMaxCells + 1> e, de_dt, de_ds, q;
  const int nearest = std::clamp(static_cast<int>(std::lround(t + half)), 0, cells);
  q[static_cast<std::size_t>(nearest)] = std::exp(-k * (t - (nearest - half)));
  for (int i = nearest + 1; i <= cells; ++i) q[static_cast<std::size_t>(i)] = q[static_cast<std::size_t>(i - 1)] * exp_k;
  for (int i = nearest - 1; i >= 0; --i) q[static_cast<std::size_t>(i)] = q[static_cast<std::size_t>(i + 1)] / exp_k;
  out.lo = cells;
  out.hi = 0;
  for (int i = 0; i <= cells; ++i) {
    const double z = k * (t - (i - half));
    const auto n = static_cast<std::size_t>(i);
    if (z > kSaturated || z < -kSaturated) {
      e[n] = z > 0 ? 1.0 : 0.0;
      de_dt[n] = de_ds[n] = 0;
      continue;
    }
    e[n] = 1.0 / (1.0 + q[n]);
    const double slope = e[n] * (1.0 - e[n]);
    de_dt[n] = k * slope;
    de_ds[n] = -z / sigma * slope;
    out.lo = std::min(out.lo, std::max(i - 1, 0));
    out.hi = std::max(out.hi, std::min(i + 1, cells));
  }
  if (out.lo >= out.hi) {  // every edge saturated: t is deep inside one cell (or outside all)
    for (int i = 0; i < cells; ++i) {
      if (e[static_cast<std::size_t>(i)] > e[static_cast<std::size_t>(i + 1)]) {
        out.lo = i;
        out.hi = i + 1;
      }
    }
  }
  for (int i = out.lo; i < out.hi; ++i) {
    const auto n = static_cast<std::size_t>(i);
    out.g[n] = e[n] - e[n + 1];
    out.dg_dt[n] = de_dt[n] - de_dt[n + 1];
    out.dg_ds[n] = de_ds[n] - de_ds[n + 1];
  }
  const auto last = static_cast<std::size_t>(cells);
  out.inside = e[0] - e[last];
  out.dinside_dt = de_dt[0] - de_dt[last];
  out.dinside_ds = de_ds[0] - de_ds[last];
}

Eigen::Matrix3d Homography(const Params& p) {
  Eigen::Matrix3d G;
  G << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), 1.0;
  return G;
}

// The homography (g22 = 1) taking four points a_k to b_k; nullopt when degenerate.
std::optional<Eigen::Matrix3d> HomographyThrough(const Corners2d& a, const Corners2d& b) {
  Eigen::Matrix<double, 8, 8> M;
  Eigen::Matrix<double, 8, 1> rhs;
  for (int k = 0; k < 4; ++k) {
    const double x = a[k].x(), y = a[k].y(), u = b[k].x(), v = b[k].y();
    M.row(2 * k) << x, y, 1, 0, 0, 0, -x * u, -y * u;
    M.row(2 * k + 1) << 0, 0, 0, x, y, 1, -x * v, -y * v;
    rhs(2 * k) = u;
    rhs(2 * k + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(M);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(rhs);
  Eigen::Matrix3d G;
  G << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  return G;
}

// Where sample q falls in the bitmap under G: (u, v) [cells] along its columns and rows, and
// the homogeneous scale w of that projection.
struct CellPoint {
  double u, v, w;
};
CellPoint ToCells(const Params& p, const Sample& q) {
  const double w = p(6) * q.x + p(7) * q.y + 1.0;
  return {(p(0) * q.x + p(1) * q.y + p(2)) / w, (p(3) * q.x + p(4) * q.y + p(5)) / w, w};
}

// The blurred white cells W at a point of both axes' steps, and W's derivatives in u, v, sigma.
struct WhiteCells {
  double W = 0, dW_du = 0, dW_dv = 0, dW_ds = 0;
};
WhiteCells WhiteAt(const TagTemplate& tag, const AxisSteps& ax, const AxisSteps& ay) {
  WhiteCells out;
  for (int row = ay.lo; row < ay.hi; ++row) {
    double row_w = 0, row_du = 0, row_ds = 0;
    for (int col = ax.lo; col < ax.hi; ++col) {
      if (!tag.white(row, col)) continue;
      const auto c = static_cast<std::size_t>(col);
      row_w += ax.g[c];
      row_du += ax.dg_dt[c];
      row_ds += ax.dg_ds[c];
    }
    const auto r = static_cast<std::size_t>(row);
    out.W += ay.g[r] * row_w;
    out.dW_du += ay.g[r] * row_du;
    out.dW_dv += ay.dg_dt[r] * row_w;
    out.dW_ds += ay.g[r] * row_ds + ay.dg_ds[r] * row_w;
  }
  return out;
}

// The model at every sample: cost, and J^T J and J^T r when `normal` is set. The photometric
// parameters enter linearly, the homography and the blur through the cells' steps.
double Evaluate(const std::vector<Sample>& samples, const TagTemplate& tag, const Params& p,
                Normal* normal, Params* gradient) {
  const int n = tag.cells();
  const double dark = p(8), contrast = p(9), beyond = p(10), sigma = p(11);
  const double exp_k = std::exp(kLogisticSlope / sigma);
  AxisSteps ax, ay;
  double cost = 0;
  if (normal != nullptr) {
    normal->setZero();
    gradient->setZero();
  }
  Params j;
  for (const Sample& q : samples) {
    const auto [u, v, w] = ToCells(p, q);
    EvaluateAxis(u, sigma, exp_k, n, ax);
    EvaluateAxis(v, sigma, exp_k, n, ay);
    const auto [W, dW_du, dW_dv, dW_ds] = WhiteAt(tag, ax, ay);
    const double O = 1.0 - ax.inside * ay.inside;
    const double M = W + beyond * O;
    const double residual = dark + contrast * M - q.value;
    cost += residual * residual;
    if (normal == nullptr) continue;
    const double dM_du = dW_du - beyond * ax.dinside_dt * ay.inside;
    const double dM_dv = dW_dv - beyond * ax.inside * ay.dinside_dt;
    const double dM_ds = dW_ds - beyond * (ax.dinside_ds * ay.inside + ax.inside * ay.dinside_ds);
    const double cu = contrast * dM_du / w, cv = contrast * dM_dv / w;
    j(0) = cu * q.x;
    j(1) = cu * q.y;
    j(2) = cu;
    j(3) = cv * q.x;
    j(4) = cv * q.y;
    j(5) = cv;
    j(6) = -(cu * u + cv * v) * q.x;
    j(7) = -(cu * u + cv * v) * q.y;
    j(8) = 1.0;
    j(9) = M;
    j(10) = contrast * O;
    j(11) = contrast * dM_ds;
    normal->selfadjointView<Eigen::Upper>().rankUpdate(j);
    *gradient += residual * j;
  }
  if (normal != nullptr) normal->triangularView<Eigen::StrictlyLower>() = normal->transpose();
  return cost;
}

// The pixels whose centres lie at least `margin` cells inside the bitmap under G.
void SelectSamples(const cv::Mat& grey, UndistortedPixelMap& map, const Eigen::Matrix3d& G,
                   const Eigen::Vector2d& centre, double scale, int cells, double margin,
                   std::vector<Sample>& samples) {
  samples.clear();
  const calibration::CameraModel& camera = map.camera();
  const Eigen::Matrix3d G_inv = G.inverse();
  const double half = 0.5 * cells, inner = half - margin;
  double x_lo = grey.cols, x_hi = -1, y_lo = grey.rows, y_hi = -1;
  for (const auto& corner : {Eigen::Vector2d(-half, -half), Eigen::Vector2d(half, -half),
                             Eigen::Vector2d(half, half), Eigen::Vector2d(-half, half)}) {
    const Eigen::Vector3d h = G_inv * corner.homogeneous();
    if (!(std::abs(h.z()) > 1e-12)) return;
    const Eigen::Vector2d px = camera.NormalizedToPixel(centre + scale * h.hnormalized());
    if (!px.allFinite()) return;
    x_lo = std::min(x_lo, px.x());
    x_hi = std::max(x_hi, px.x());
    y_lo = std::min(y_lo, px.y());
    y_hi = std::max(y_hi, px.y());
  }
  // Distortion bends the bitmap's edges between its corners: one pixel of slack.
  const int x0 = std::max(0, static_cast<int>(std::floor(x_lo)) - 1);
  const int x1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(x_hi)) + 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(y_lo)) - 1);
  const int y1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(y_hi)) + 1);
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d xy = (map.At(x, y) - centre) / scale;
      const Eigen::Vector3d uvw = G * xy.homogeneous();
      const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
      if (std::abs(u) <= inner && std::abs(v) <= inner) samples.push_back({xy.x(), xy.y(), double(row[x])});
    }
  }
}

// Dark, contrast and beyond by linear least squares at a fixed homography and blur.
bool InitialPhotometry(const std::vector<Sample>& samples, const TagTemplate& tag, Params& p) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  AxisSteps ax, ay;
  const double exp_k = std::exp(kLogisticSlope / p(11));
  for (const Sample& q : samples) {
    const CellPoint at = ToCells(p, q);
    EvaluateAxis(at.u, p(11), exp_k, tag.cells(), ax);
    EvaluateAxis(at.v, p(11), exp_k, tag.cells(), ay);
    const double W = WhiteAt(tag, ax, ay).W;
    const Eigen::Vector3d f(1.0, W, 1.0 - ax.inside * ay.inside);
    A += f * f.transpose();
    b += q.value * f;
  }
  A.diagonal() += Eigen::Vector3d::Constant(1e-9);
  const Eigen::Vector3d abc = A.ldlt().solve(b);
  if (!abc.allFinite() || !(abc(1) > kMinContrast)) return false;
  p(8) = abc(0);
  p(9) = abc(1);
  p(10) = abc(2) / abc(1);
  return true;
}

bool Solve(const std::vector<Sample>& samples, const TagTemplate& tag, int max_iterations, Params& p,
           double& cost) {
  Normal A, A_next;
  Params g, g_next;
  cost = Evaluate(samples, tag, p, &A, &g);
  double lambda = 1e-3;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    Normal damped = A;
    damped.diagonal() *= 1.0 + lambda;
    damped.diagonal().array() += 1e-12;
    const Params step = -damped.ldlt().solve(g);
    if (!step.allFinite()) return false;
    // Converged when the (barely damped) step would move the bitmap by less than 1e-4 cells
    // (the preconditioned coordinates reach about 6): further steps only trade rounding.
    if (lambda < 1 && step.head<8>().cwiseAbs().maxCoeff() * 6 < 1e-4 && std::abs(step(11)) < 1e-4) break;
    Params candidate = p + step;
    candidate(11) = std::clamp(candidate(11), kMinSigmaCells, kMaxSigmaCells);
    const double candidate_cost = Evaluate(samples, tag, candidate, &A_next, &g_next);
    if (candidate_cost < cost) {
      p = candidate;
      cost = candidate_cost;
      A = A_next;
      g = g_next;
      lambda = std::max(lambda * 0.1, 1e-9);
    } else {
      lambda *= 10;
      if (lambda > 1e8) break;
    }
  }
  return p.allFinite() && p(9) > kMinContrast;
}

}  // namespace

TagTemplate::TagTemplate(const cv::Mat& bitmap, int cells_across_border)
    : cells_(bitmap.cols), border_(cells_across_border) {
  if (bitmap.type() != CV_8UC1 || bitmap.rows != bitmap.cols || bitmap.cols < 1 || bitmap.cols > kMaxCells ||
      cells_across_border < 1 || cells_across_border > bitmap.cols) {
    throw std::invalid_argument("tag template: a square CV_8UC1 bitmap of 1.." + std::to_string(kMaxCells) +
                                " cells with its border inside it is required, not " +
                                std::to_string(bitmap.cols) + "x" + std::to_string(bitmap.rows) +
                                " with border " + std::to_string(cells_across_border));
  }
  white_.resize(static_cast<std::size_t>(cells_ * cells_));
  for (int row = 0; row < cells_; ++row) {
    for (int col = 0; col < cells_; ++col) {
      white_[static_cast<std::size_t>(row * cells_ + col)] = bitmap.at<std::uint8_t>(row, col) > 127 ? 1 : 0;
    }
  }
}

RefinedCorners FitTagTemplate(const cv::Mat& grey, UndistortedPixelMap& map, const Corners2d& corners_px,
                              const TagTemplate& tag, const TagTemplateSettings& settings) {
  const calibration::CameraModel& camera = map.camera();
  RefinedCorners result;
  result.px = corners_px;
  for (int k = 0; k < 4; ++k) result.xy[k] = camera.PixelToNormalized(corners_px[k]);
  if (!settings.enabled || grey.empty() || grey.type() != CV_8UC1 || grey.cols != camera.width_px ||
      grey.rows != camera.height_px) {
    return result;
  }
  // Preconditioning: coordinates about the quad's centre in units of one cell, so that every
  // parameter of G is of order one.
  const double border_half = 0.5 * tag.cells_across_border();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double perimeter = 0;
  for (int k = 0; k < 4; ++k) {
    centre += 0.25 * result.xy[k];
    perimeter += (result.xy[(k + 1) % 4] - result.xy[k]).norm();
  }
  const double scale = perimeter / 4 / tag.cells_across_border();
  if (!(scale > 0) || !centre.allFinite()) return result;
  // libapriltag's corner order: tag coordinates (-1, +1), (+1, +1), (+1, -1), (-1, -1), x along
  // the bitmap's columns and y along its rows.
  const Corners2d cell_corners{Eigen::Vector2d(-border_half, border_half), Eigen::Vector2d(border_half, border_half),
                               Eigen::Vector2d(border_half, -border_half), Eigen::Vector2d(-border_half, -border_half)};
  Corners2d preconditioned;
  for (int k = 0; k < 4; ++k) preconditioned[k] = (result.xy[k] - centre) / scale;
  const std::optional<Eigen::Matrix3d> G0 = HomographyThrough(preconditioned, cell_corners);
  if (!G0) return result;
  Params p;
  p << (*G0)(0, 0), (*G0)(0, 1), (*G0)(0, 2), (*G0)(1, 0), (*G0)(1, 1), (*G0)(1, 2), (*G0)(2, 0), (*G0)(2, 1), 0, 0,
      1, 0;
  // Blur in cells: the pixel's area (sigma^2 = 1/12 px^2) and about half a pixel of optics.
  const double cell_px = perimeter / 4 / tag.cells_across_border() * std::sqrt(camera.fu * camera.fv);
  if (!(cell_px >= settings.min_cell_px)) return result;
  p(11) = std::clamp(std::sqrt(0.25 + 1.0 / 12) / cell_px, kMinSigmaCells, kMaxSigmaCells);

  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(std::pow(tag.cells() * cell_px + 4, 2)));
  double cost = 0;
  const std::size_t min_samples = static_cast<std::size_t>(2 * kParams);
  const auto max_samples = static_cast<std::size_t>(4 * std::pow(tag.cells() * cell_px + 4, 2));
  for (int pass = 0; pass < settings.passes; ++pass) {
    SelectSamples(grey, map, Homography(p), centre, scale, tag.cells(), settings.margin_cells, samples);
    // A degenerate start (corners nearly collinear) can map the bitmap over much of the image:
    // no tag of this size covers more than four times its own area.
    if (samples.size() < min_samples || samples.size() > max_samples) return result;
    if (pass == 0 && !InitialPhotometry(samples, tag, p)) return result;
    if (!Solve(samples, tag, settings.max_iterations, p, cost)) return result;
  }
  const Eigen::Matrix3d G_inv = Homography(p).inverse();
  Corners2d xy, px;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d h = G_inv * cell_corners[k].homogeneous();
    xy[k] = centre + scale * h.hnormalized();
    px[k] = camera.NormalizedToPixel(xy[k]);
    if (!px[k].allFinite() || (px[k] - corners_px[k]).norm() > settings.max_shift_px) return result;
  }
  result.xy = xy;
  result.px = px;
  result.refined_edges = 4;
  result.edge_rms = std::sqrt(cost / static_cast<double>(samples.size()));
  return result;
}

}  // namespace pointguard::perception
