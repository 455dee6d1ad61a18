#include "pointguard/robot_sim/stereo_renderer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/apriltag_family.h"

namespace pointguard::robot_sim {

namespace {

using calibration::CameraModel;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kNearM = 1e-3;   // near plane for screen bounds [m]
constexpr int kCellBits = 12;     // surface id = primitive << kCellBits | cell
constexpr int kBackFace = (1 << kCellBits) - 1;
constexpr int kBackground = -1;
constexpr double kCardBackGrey = 160;  // the unprinted back of a card [grey levels]
constexpr int kMaxTargets = 64;        // visibility bookkeeping uses one bit per target
constexpr std::size_t kNoiseBank = std::size_t{1} << 20;  // > pixels of a 1280 x 800 image

// SplitMix64: decorrelates the per-image noise seeds derived from one frame seed.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Bilinear lookup in a CV_32F texture that repeats mirrored; (u, v) = (column, row) with
// texel centres at integers.
float SampleMirrored(const cv::Mat& texture, double u, double v) {
  const auto wrap = [](long i, int n) {
    const long period = 2L * n;
    long m = i % period;
    if (m < 0) m += period;
    return static_cast<int>(m < n ? m : period - 1 - m);
  };
  const double fu = std::floor(u), fv = std::floor(v);
  const long u0 = static_cast<long>(fu), v0 = static_cast<long>(fv);
  const float au = static_cast<float>(u - fu), av = static_cast<float>(v - fv);
  const int c0 = wrap(u0, texture.cols), c1 = wrap(u0 + 1, texture.cols);
  const float* r0 = texture.ptr<float>(wrap(v0, texture.rows));
  const float* r1 = texture.ptr<float>(wrap(v0 + 1, texture.rows));
  const float top = r0[c0] + au * (r0[c1] - r0[c0]);
  const float bottom = r1[c0] + au * (r1[c1] - r1[c0]);
  return top + av * (bottom - top);
}

// A grey texture as CV_32F, slightly smoothed so that minification does not alias badly.
cv::Mat PrepareTexture(const cv::Mat& texture) {
  if (texture.empty()) return {};
  cv::Mat grey = texture;
  if (texture.channels() == 3) cv::cvtColor(texture, grey, cv::COLOR_BGR2GRAY);
  cv::Mat as_float;
  grey.convertTo(as_float, CV_32F);
  cv::GaussianBlur(as_float, as_float, cv::Size(0, 0), 0.8);
  return as_float;
}

// The normalised-coordinate box [x0, x1] x [y0, y1] covering the parts of a convex solid
// (given by vertices and edges in the camera frame) in front of the near plane.
struct NormalizedBox {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  bool empty() const { return x0 > x1; }
  void Add(const Vector3d& p) {
    const double x = p.x() / p.z(), y = p.y() / p.z();
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
};

template <std::size_t V, std::size_t E>
NormalizedBox ClippedBounds(const std::array<Vector3d, V>& p_C,
                            const std::array<std::array<int, 2>, E>& edges) {
  NormalizedBox box;
  for (const Vector3d& p : p_C) {
    if (p.z() >= kNearM) box.Add(p);
  }
  for (const auto& [i, j] : edges) {
    const Vector3d& a = p_C[static_cast<std::size_t>(i)];
    const Vector3d& b = p_C[static_cast<std::size_t>(j)];
    if ((a.z() < kNearM) != (b.z() < kNearM)) {
      box.Add(a + (kNearM - a.z()) / (b.z() - a.z()) * (b - a));
    }
  }
  return box;
}

constexpr std::array<std::array<int, 2>, 4> kQuadEdges{{{0, 1}, {1, 2}, {2, 3}, {3, 0}}};
constexpr std::array<std::array<int, 2>, 12> kBoxEdges{{{0, 1}, {2, 3}, {4, 5}, {6, 7},
                                                        {0, 2}, {1, 3}, {4, 6}, {5, 7},
                                                        {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// One camera's rays (normalised coordinates at every pixel corner) and its cached
// background image.
class CameraRaster {
 public:
  explicit CameraRaster(const CameraModel& camera)
      : camera_(camera),
        width_(camera.width_px),
        height_(camera.height_px),
        corners_(static_cast<std::size_t>((width_ + 1) * (height_ + 1))) {
    for (int v = 0; v <= height_; ++v) {
      for (int u = 0; u <= width_; ++u) {
        const Vector2d xy = camera.PixelToNormalized({u - 0.5, v - 0.5});
        corners_[Index(u, v)] = xy;
        extent_.Add({xy.x(), xy.y(), 1.0});
      }
    }
  }

  int width() const { return width_; }
  int height() const { return height_; }
  const CameraModel& camera() const { return camera_; }
  // Normalised coordinates of pixel corner (u - 1/2, v - 1/2), u in [0, w], v in [0, h].
  const Vector2d& Corner(int u, int v) const { return corners_[Index(u, v)]; }
  // A point inside pixel (u, v) at fractions (fx, fy) from its top-left corner: bilinear in
  // the corner rays (the lens map is smooth: the error is far below 1e-3 px).
  Vector2d Inside(int u, int v, double fx, double fy) const {
    const Vector2d& c00 = Corner(u, v);
    const Vector2d& c10 = Corner(u + 1, v);
    const Vector2d& c01 = Corner(u, v + 1);
    const Vector2d& c11 = Corner(u + 1, v + 1);
    return c00 + fx * (c10 - c00) + fy * (c01 - c00) + fx * fy * (c11 - c10 - c01 + c00);
  }

  // Pixels whose rays can fall inside a normalised box, inflated by one pixel so that the
  // corner samples around them are covered too; empty when off the image.
  cv::Rect PixelBounds(const NormalizedBox& box) const {
    if (box.empty()) return {};
    const double x0 = std::max(box.x0, extent_.x0), x1 = std::min(box.x1, extent_.x1);
    const double y0 = std::max(box.y0, extent_.y0), y1 = std::min(box.y1, extent_.y1);
    if (x0 > x1 || y0 > y1) return {};
    // Distortion bends the box's edges: bound the image of its sampled boundary.
    constexpr int kSamples = 16;
    double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
    for (int i = 0; i <= kSamples; ++i) {
      const double s = static_cast<double>(i) / kSamples;
      for (const Vector2d& xy : {Vector2d(x0 + s * (x1 - x0), y0), Vector2d(x0 + s * (x1 - x0), y1),
                                 Vector2d(x0, y0 + s * (y1 - y0)), Vector2d(x1, y0 + s * (y1 - y0))}) {
        const Vector2d uv = camera_.NormalizedToPixel(xy);
        u0 = std::min(u0, uv.x());
        u1 = std::max(u1, uv.x());
        v0 = std::min(v0, uv.y());
        v1 = std::max(v1, uv.y());
      }
    }
    constexpr double kMarginPx = 2;
    const int left = std::max(0, static_cast<int>(std::floor(u0 - kMarginPx)));
    const int top = std::max(0, static_cast<int>(std::floor(v0 - kMarginPx)));
    const int right = std::min(width_ - 1, static_cast<int>(std::ceil(u1 + kMarginPx)));
    const int bottom = std::min(height_ - 1, static_cast<int>(std::ceil(v1 + kMarginPx)));
    if (left > right || top > bottom) return {};
    return {left, top, right - left + 1, bottom - top + 1};
  }

  // True when the capsule (sphere when a == b) lies wholly beyond one side plane of the
  // view frustum or behind the camera: the hull of two spheres is beyond a plane when both are.
  bool Culled(const Vector3d& a, const Vector3d& b, double radius) const {
    const auto beyond = [&](const Vector3d& n) {  // plane through the centre, normal n (outward)
      const double scale = 1.0 / n.norm();
      return n.dot(a) * scale > radius && n.dot(b) * scale > radius;
    };
    return beyond({1, 0, -extent_.x1}) || beyond({-1, 0, extent_.x0}) ||
           beyond({0, 1, -extent_.y1}) || beyond({0, -1, extent_.y0}) || beyond({0, 0, -1});
  }

  // The background seen from X_BC (CV_32F), re-rendered only when the camera moves.
  const cv::Mat& Background(const robot_sim::Background& room, const cv::Mat& wall,
                            const cv::Mat& floor, const Eigen::Isometry3d& X_BC) {
    if (!background_.empty() && X_BC.isApprox(background_pose_, 0.0)) return background_;
    background_.create(height_, width_, CV_32F);
    const Eigen::Matrix3d R_BC = X_BC.linear();
    const Vector3d p_BC = X_BC.translation();
    constexpr double kWallTopM = 2.2;   // the wall texture's first row is at this height
    constexpr double kWallLight = 0.9;  // the floor is lit more obliquely than the wall
    constexpr double kFloorLight = 0.7;
    constexpr float kNoHit = 100;       // grey of rays that meet neither wall nor floor
    for (int v = 0; v < height_; ++v) {
      float* row = background_.ptr<float>(v);
      for (int u = 0; u < width_; ++u) {
        const Vector2d xy = Inside(u, v, 0.5, 0.5);
        const Vector3d d_B = R_BC * Vector3d(xy.x(), xy.y(), 1.0);
        double t = std::numeric_limits<double>::infinity();
        bool on_wall = false;
        if (d_B.x() > 1e-9) {
          const double t_wall = (room.wall_x_m - p_BC.x()) / d_B.x();
          if (t_wall > 0) {
            t = t_wall;
            on_wall = true;
          }
        }
        if (d_B.z() < -1e-9) {
          const double t_floor = -p_BC.z() / d_B.z();
          if (t_floor > 0 && t_floor < t) {
            t = t_floor;
            on_wall = false;
          }
        }
        if (!std::isfinite(t)) {
          row[u] = kNoHit;
          continue;
        }
        const Vector3d p_B = p_BC + t * d_B;
        // Texture columns run to the robot's right (-y), centred straight ahead.
        const double column = -p_B.y() / room.texel_m;
        if (on_wall) {
          row[u] = static_cast<float>(kWallLight) *
                   (wall.empty() ? 128.f
                                 : SampleMirrored(wall, column + 0.5 * wall.cols, (kWallTopM - p_B.z()) / room.texel_m));
        } else {
          row[u] = static_cast<float>(kFloorLight) *
                   (floor.empty() ? 128.f
                                  : SampleMirrored(floor, column + 0.5 * floor.cols,
                                                   (room.wall_x_m - p_B.x()) / room.texel_m));
        }
      }
    }
    background_pose_ = X_BC;
    return background_;
  }

 private:
  std::size_t Index(int u, int v) const { return static_cast<std::size_t>(v * (width_ + 1) + u); }

  CameraModel camera_;
  int width_, height_;
  std::vector<Vector2d> corners_;
  NormalizedBox extent_;
  cv::Mat background_;
  Eigen::Isometry3d background_pose_ = Eigen::Isometry3d::Identity();
};

// A tag card in one camera's frame.
struct CardInCamera {
  // Maps a ray (x, y, 1) to (a_x, a_y, 1) / depth: a [m] in the tag plane, depth along z_C.
  Eigen::Matrix3d G;
  bool front = false;      // the printed face looks at the camera
  bool drawable = false;   // not seen edge-on
  const std::vector<float>* cells = nullptr;  // radiance per card cell, row-major, n x n
  int n = 0;               // cells across the card
  double half_card = 0;    // [m]
  double half_tag = 0;     // half the black border [m]
  double inv_cell = 0;     // [1/m]
  float shade = 1;         // illumination of the card plane
  cv::Rect rect;
};

struct CapsuleInCamera {
  Vector3d a, u;  // end A and unit axis in C (u = 0 for a sphere)
  double length = 0, radius = 0;
  float albedo = 0;
  cv::Rect rect;
};

struct Sample {
  int surface = kBackground;
  float value = 0;  // radiance [grey levels]; meaningless for the background
};

bool Contains(const cv::Rect& rect, int u, int v) {
  return u >= rect.x && v >= rect.y && u < rect.x + rect.width && v < rect.y + rect.height;
}

// Depth (z in C) at which the ray (x, y, 1) enters the sphere, or +inf.
double SphereDepth(const Vector3d& r, double rr, const Vector3d& c, double radius2) {
  const double rc = r.dot(c);
  const double disc = rc * rc - rr * (c.squaredNorm() - radius2);
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = (rc - std::sqrt(disc)) / rr;
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

// Depth at which the ray (x, y, 1) from the camera centre enters the capsule, or +inf.
// The capsule lies inside the infinite cylinder about its axis, so where the ray enters that
// cylinder between the ends it enters the capsule; entering beyond end A (or B) it can only
// enter the capsule through that end's sphere.
double CapsuleDepth(const Vector3d& r, const CapsuleInCamera& c) {
  const double rr = r.squaredNorm();
  // Most rays in a capsule's screen bounds miss it: reject them on its bounding sphere.
  const Vector3d m = c.a + 0.5 * c.length * c.u;
  const double bound = 0.5 * c.length + c.radius;
  if (m.cross(r).squaredNorm() > bound * bound * rr) return std::numeric_limits<double>::infinity();
  const double radius2 = c.radius * c.radius;
  if (c.length == 0) return SphereDepth(r, rr, c.a, radius2);
  const Vector3d w = -c.a;
  const Vector3d r_perp = r - r.dot(c.u) * c.u;
  const Vector3d w_perp = w - w.dot(c.u) * c.u;
  const double A = r_perp.squaredNorm();
  if (A < 1e-12) {  // looking along the axis: the nearer end sphere
    return std::min(SphereDepth(r, rr, c.a, radius2), SphereDepth(r, rr, c.a + c.length * c.u, radius2));
  }
  const double B = 2 * r_perp.dot(w_perp);
  const double C = w_perp.squaredNorm() - radius2;
  if (C <= 0) {  // the camera is inside the infinite cylinder, beyond an end
    return std::min(SphereDepth(r, rr, c.a, radius2), SphereDepth(r, rr, c.a + c.length * c.u, radius2));
  }
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = (-B - std::sqrt(disc)) / (2 * A);
  const double s = (t * r + w).dot(c.u);
  if (s < 0) return SphereDepth(r, rr, c.a, radius2);
  if (s > c.length) return SphereDepth(r, rr, c.a + c.length * c.u, radius2);
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

// Traces rays of one camera against the cards and capsules of one frame.
class FrameTracer {
 public:
  FrameTracer(std::vector<CardInCamera>& cards, std::vector<CapsuleInCamera>& capsules,
              const Vector3d& light_C)
      : cards_(cards), capsules_(capsules), light_C_(light_C) {}

  // The nearest surface along ray (x, y, 1) among the primitives whose pixel bounds hold
  // pixel (u, v). `in_square` gets one bit per card whose black square the ray meets.
  Sample Trace(const Vector2d& xy, int u, int v, std::uint64_t* in_square = nullptr) const {
    const Vector3d r(xy.x(), xy.y(), 1.0);
    double best = std::numeric_limits<double>::infinity();
    int surface = kBackground;
    float value = 0;
    for (std::size_t i = 0; i < cards_.size(); ++i) {
      const CardInCamera& card = cards_[i];
      if (!card.drawable || !Contains(card.rect, u, v)) continue;
      const Vector3d g = card.G * r;
      if (g.z() <= 0) continue;  // the plane is behind the camera along this ray
      const double depth = 1.0 / g.z();
      const double ax = g.x() * depth, ay = g.y() * depth;
      if (std::abs(ax) > card.half_card || std::abs(ay) > card.half_card) continue;
      if (in_square != nullptr && card.front && std::abs(ax) <= card.half_tag &&
          std::abs(ay) <= card.half_tag) {
        *in_square |= std::uint64_t{1} << i;
      }
      if (depth >= best) continue;
      best = depth;
      if (!card.front) {
        surface = static_cast<int>(i) << kCellBits | kBackFace;
        value = static_cast<float>(kCardBackGrey) * card.shade;
        continue;
      }
      const int col = std::clamp(static_cast<int>((ax + card.half_card) * card.inv_cell), 0, card.n - 1);
      const int row = std::clamp(static_cast<int>((ay + card.half_card) * card.inv_cell), 0, card.n - 1);
      const int cell = row * card.n + col;
      surface = static_cast<int>(i) << kCellBits | cell;
      value = (*card.cells)[static_cast<std::size_t>(cell)] * card.shade;
    }
    int nearest_capsule = -1;
    for (std::size_t k = 0; k < capsules_.size(); ++k) {
      const CapsuleInCamera& capsule = capsules_[k];
      if (!Contains(capsule.rect, u, v)) continue;
      const double depth = CapsuleDepth(r, capsule);
      if (depth < best) {
        best = depth;
        nearest_capsule = static_cast<int>(k);
      }
    }
    if (nearest_capsule >= 0) {
      const CapsuleInCamera& capsule = capsules_[static_cast<std::size_t>(nearest_capsule)];
      const Vector3d q = best * r;
      const double s = std::clamp((q - capsule.a).dot(capsule.u), 0.0, capsule.length);
      const Vector3d normal = (q - capsule.a - s * capsule.u).normalized();
      // Lambertian with an ambient term, so the far side of an arm is dark but not black.
      const double lambert = std::max(0.0, normal.dot(light_C_));
      surface = static_cast<int>(cards_.size() + static_cast<std::size_t>(nearest_capsule)) << kCellBits;
      value = capsule.albedo * static_cast<float>(255.0 * (0.25 + 0.75 * lambert));
    }
    return {surface, value};
  }

  // Pixel (u, v) is inside some card's screen bounds.
  bool NearCard(int u, int v) const {
    for (const CardInCamera& card : cards_) {
      if (card.drawable && Contains(card.rect, u, v)) return true;
    }
    return false;
  }

  // Capsules shade smoothly; a card cell or face is one flat colour.
  bool Smooth(int surface) const {
    return surface >= 0 && (surface >> kCellBits) >= static_cast<int>(cards_.size());
  }

 private:
  std::vector<CardInCamera>& cards_;
  std::vector<CapsuleInCamera>& capsules_;
  Vector3d light_C_;
};

}  // namespace

std::array<Vector3d, 4> TagCorners(double tag_size_m) {
  const double h = tag_size_m / 2;
  return {Vector3d(-h, h, 0), Vector3d(h, h, 0), Vector3d(h, -h, 0), Vector3d(-h, -h, 0)};
}

void ValidateRenderSettings(const RenderSettings& s) {
  const auto fail = [](const std::string& field, double value, const std::string& what) {
    throw std::invalid_argument("render settings: " + field + ": " + std::to_string(value) + " " + what);
  };
  if (!(s.tag_size_m > 0) || !std::isfinite(s.tag_size_m)) fail("tag_size_m", s.tag_size_m, "is not a positive length");
  if (s.quiet_zone_cells < 0 || s.quiet_zone_cells > 8) fail("quiet_zone_cells", s.quiet_zone_cells, "is not in 0..8");
  if (s.supersampling < 1 || s.supersampling > 16) fail("supersampling", s.supersampling, "is not in 1..16");
  if (!std::isfinite(s.tag_black) || !std::isfinite(s.tag_white) || s.tag_black >= s.tag_white) {
    fail("tag_black", s.tag_black, "must be finite and below tag_white");
  }
  if (!(s.gain > 0) || !std::isfinite(s.gain)) fail("gain", s.gain, "is not positive");
  if (!std::isfinite(s.offset)) fail("offset", s.offset, "is not finite");
  if (!(s.blur_sigma_px >= 0) || s.blur_sigma_px > 20) fail("blur_sigma_px", s.blur_sigma_px, "is not in [0, 20]");
  if (!(s.noise_sigma >= 0) || s.noise_sigma > 100) fail("noise_sigma", s.noise_sigma, "is not in [0, 100]");
}

cv::Mat ProceduralTexture(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(Mix(seed));
  cv::Mat sum = cv::Mat::zeros(size, CV_32F);
  double weight = 1.0;
  // Octaves from blotches a quarter of the texture wide down to 4-texel speckle.
  for (int cell = std::max(size.width, size.height) / 4; cell >= 4; cell /= 2) {
    cv::Mat coarse(std::max(2, size.height / cell + 2), std::max(2, size.width / cell + 2), CV_32F);
    rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
    sum += weight * fine(cv::Rect(0, 0, size.width, size.height));
    weight *= 0.6;
  }
  cv::Mat texture;
  cv::normalize(sum, texture, 50, 200, cv::NORM_MINMAX, CV_8U);
  return texture;
}

std::filesystem::path DefaultBackgroundPhoto() {
  return "/usr/share/doc/opencv-doc/examples/data/building.jpg";
}

Background MakeBackground(const std::filesystem::path& photo, std::uint64_t seed) {
  Background room;
  cv::Mat wall = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
  if (wall.empty()) wall = ProceduralTexture({800, 600}, seed);
  // Compress the photo's range a little: a wall is lit less than the targets held up to the robot.
  wall.convertTo(room.wall, CV_8U, 0.75, 25);
  room.floor = ProceduralTexture({512, 512}, Mix(seed + 1));
  return room;
}

struct StereoRenderer::Impl {
  calibration::StereoRig rig;
  RenderSettings settings;
  Background room;
  cv::Mat wall, floor;  // CV_32F, prepared
  calibration::TagFamily family;
  std::vector<std::vector<float>> card_cells;  // per tag id, filled on first use
  std::array<std::unique_ptr<CameraRaster>, 2> rasters;
  std::vector<CardInCamera> cards;
  std::vector<CapsuleInCamera> capsules;
  cv::Mat radiance, exposure_sum;
  std::vector<float> noise_bank;  // unit normal samples, drawn on first use

  Impl(const calibration::StereoRig& rig_in, const RenderSettings& settings_in, Background room_in)
      : rig(rig_in), settings(settings_in), room(std::move(room_in)), family(settings_in.tag_family) {
    ValidateRenderSettings(settings);
    wall = PrepareTexture(room.wall);
    floor = PrepareTexture(room.floor);
    card_cells.resize(static_cast<std::size_t>(family.size()));
    rasters[0] = std::make_unique<CameraRaster>(rig.cam0);
    rasters[1] = std::make_unique<CameraRaster>(rig.cam1);
  }

  const std::vector<float>& Cells(int id) {
    if (id < 0 || id >= family.size()) {
      throw std::out_of_range("tag id " + std::to_string(id) + " is not in " + family.name());
    }
    std::vector<float>& cells = card_cells[static_cast<std::size_t>(id)];
    if (cells.empty()) {
      const cv::Mat bitmap = family.Bitmap(id);
      const int q = settings.quiet_zone_cells;
      const int n = bitmap.cols + 2 * q;
      cells.assign(static_cast<std::size_t>(n * n), static_cast<float>(settings.tag_white));
      for (int r = 0; r < bitmap.rows; ++r) {
        for (int c = 0; c < bitmap.cols; ++c) {
          const float level = bitmap.at<std::uint8_t>(r, c) / 255.f;
          cells[static_cast<std::size_t>((r + q) * n + c + q)] =
              static_cast<float>(settings.tag_black + level * (settings.tag_white - settings.tag_black));
        }
      }
    }
    return cells;
  }

  // The exposure's mean radiance, developed into an image; the truth of its middle scene.
  CameraView RenderCamera(int index, std::span<const Scene> exposure, const Eigen::Isometry3d& X_BC,
                          std::uint64_t seed) {
    const std::size_t middle = exposure.size() / 2;
    CameraView view;
    if (exposure.size() == 1) {
      view = Draw(index, exposure[0], X_BC);
    } else {
      exposure_sum.create(rasters[static_cast<std::size_t>(index)]->height(),
                          rasters[static_cast<std::size_t>(index)]->width(), CV_32F);
      exposure_sum.setTo(0);
      for (std::size_t i = 0; i < exposure.size(); ++i) {
        CameraView drawn = Draw(index, exposure[i], X_BC);
        if (i == middle) view = std::move(drawn);
        exposure_sum += radiance;
      }
      exposure_sum.convertTo(radiance, CV_32F, 1.0 / static_cast<double>(exposure.size()));
    }
    view.image = Develop(seed);
    return view;
  }

  // Renders one scene's radiance into `radiance` and returns its truth (no image yet).
  CameraView Draw(int index, const Scene& scene, const Eigen::Isometry3d& X_BC) {
    CameraRaster& raster = *rasters[static_cast<std::size_t>(index)];
    const CameraModel& camera = raster.camera();
    const Eigen::Isometry3d X_CB = X_BC.inverse();
    // Light from above and behind the robot's head, in C.
    const Vector3d light_C = (X_CB.linear() * Vector3d(-0.4, 0.3, 1.0)).normalized();

    const int border = family.width_at_border();
    const int n_cells = family.total_width() + 2 * settings.quiet_zone_cells;
    const double cell_m = settings.tag_size_m / border;
    cards.resize(scene.targets.size());
    for (std::size_t i = 0; i < scene.targets.size(); ++i) {
      const Eigen::Isometry3d X_CT = X_CB * scene.targets[i].X_BT;
      CardInCamera& card = cards[i];
      card.cells = &Cells(scene.targets[i].id);
      card.n = n_cells;
      card.half_card = 0.5 * n_cells * cell_m;
      card.half_tag = 0.5 * settings.tag_size_m;
      card.inv_cell = 1.0 / cell_m;
      Eigen::Matrix3d H;
      H << X_CT.linear().col(0), X_CT.linear().col(1), X_CT.translation();
      const Vector3d n_C = X_CT.linear().col(2);
      card.front = n_C.dot(X_CT.translation()) > 0;
      // Lambertian on the face towards the camera, mostly ambient: paper is matte.
      const double lambert = std::abs(n_C.dot(light_C));
      card.shade = static_cast<float>(0.8 + 0.2 * lambert);
      // det H = n_C . t_CT: zero when the camera lies in the card's plane (seen edge-on).
      card.drawable = std::abs(n_C.dot(X_CT.translation())) > 1e-9;
      card.G = card.drawable ? Eigen::Matrix3d(H.inverse()) : Eigen::Matrix3d::Zero();
      std::array<Vector3d, 4> corners_C;
      for (int k = 0; k < 4; ++k) {
        const double sx = (k == 1 || k == 2) ? 1 : -1, sy = (k < 2) ? 1 : -1;
        corners_C[static_cast<std::size_t>(k)] = X_CT * Vector3d(sx * card.half_card, sy * card.half_card, 0);
      }
      card.rect = card.drawable ? raster.PixelBounds(ClippedBounds(corners_C, kQuadEdges)) : cv::Rect();
    }
    capsules.resize(scene.occluders.size());
    for (std::size_t k = 0; k < scene.occluders.size(); ++k) {
      const Occluder& occluder = scene.occluders[k];
      CapsuleInCamera& capsule = capsules[k];
      capsule.a = X_CB * occluder.p_BA;
      const Vector3d ab = X_CB * occluder.p_BB - capsule.a;
      capsule.length = ab.norm();
      capsule.u = capsule.length > 1e-9 ? Vector3d(ab / capsule.length) : Vector3d::Zero();
      if (capsule.length <= 1e-9) capsule.length = 0;
      capsule.radius = occluder.radius;
      capsule.albedo = static_cast<float>(occluder.albedo);
      const Vector3d lo = capsule.a.cwiseMin(capsule.a + ab) - Vector3d::Constant(capsule.radius);
      const Vector3d hi = capsule.a.cwiseMax(capsule.a + ab) + Vector3d::Constant(capsule.radius);
      std::array<Vector3d, 8> box;
      for (int v = 0; v < 8; ++v) {
        box[static_cast<std::size_t>(v)] = {(v & 1) ? hi.x() : lo.x(), (v & 2) ? hi.y() : lo.y(),
                                            (v & 4) ? hi.z() : lo.z()};
      }
      capsule.rect = raster.Culled(capsule.a, capsule.a + ab, capsule.radius)
                         ? cv::Rect()
                         : raster.PixelBounds(ClippedBounds(box, kBoxEdges));
    }

    // Only what can reach the image is traced (the robot's legs and chest are out of view).
    std::erase_if(capsules, [](const CapsuleInCamera& capsule) { return capsule.rect.area() == 0; });

    const cv::Mat& background = raster.Background(room, wall, floor, X_BC);
    background.copyTo(radiance);
    std::vector<long> square_total(cards.size(), 0), square_visible(cards.size(), 0), square_behind_occluder(cards.size(), 0);
    cv::Rect region;
    for (const CardInCamera& card : cards) region |= card.rect;
    for (const CapsuleInCamera& capsule : capsules) region |= capsule.rect;
    if (region.area() > 0) {
      Rasterise(raster, region, background, light_C, square_total, square_visible, square_behind_occluder);
    }

    CameraView view;
    view.targets.resize(scene.targets.size());
    const std::array<Vector3d, 4> corners_T = TagCorners(settings.tag_size_m);
    for (std::size_t i = 0; i < scene.targets.size(); ++i) {
      TargetView& target = view.targets[i];
      target.id = scene.targets[i].id;
      const Eigen::Isometry3d X_CT = X_CB * scene.targets[i].X_BT;
      bool in_view = cards[i].front;
      for (std::size_t k = 0; k < 4; ++k) {
        const std::optional<Vector2d> uv = camera.Project(X_CT * corners_T[k]);
        if (uv) {
          target.corners_px[k] = *uv;
          in_view = in_view && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= camera.width_px - 1 &&
                    uv->y() <= camera.height_px - 1;
        } else {
          target.corners_px[k] = Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
          in_view = false;
        }
      }
      if (!in_view) {
        target.visibility = datasets::Visibility::kOutOfView;
        target.visible_fraction = 0;
        continue;
      }
      target.visible_fraction =
          square_total[i] > 0 ? static_cast<double>(square_visible[i]) / static_cast<double>(square_total[i]) : 0;
      target.occluder_fraction = square_total[i] > 0
                                     ? static_cast<double>(square_behind_occluder[i]) / static_cast<double>(square_total[i])
                                     : 0;
      target.visibility = square_visible[i] == square_total[i] && square_total[i] > 0
                              ? datasets::Visibility::kVisible
                              : datasets::Visibility::kOccluded;
    }

    return view;
  }

  // Draws the primitives over the background inside `region` (pixel rows and columns).
  void Rasterise(const CameraRaster& raster, const cv::Rect& region, const cv::Mat& background,
                 const Vector3d& light_C, std::vector<long>& square_total,
                 std::vector<long>& square_visible, std::vector<long>& square_behind_occluder) {
    const FrameTracer tracer(cards, capsules, light_C);
    const int n = settings.supersampling;
    const float inv_samples = 1.0f / static_cast<float>(n * n);
    const int columns = region.width + 1;
    std::vector<Sample> top(static_cast<std::size_t>(columns)), bottom(top.size());
    const auto trace_corner_row = [&](int v, std::vector<Sample>& row) {
      for (int c = 0; c < columns; ++c) {
        const int u = region.x + c;
        // A corner is shared by up to four pixels: trace it with the primitives of the
        // pixel below-right, clamped to the region, which the inflated bounds cover.
        row[static_cast<std::size_t>(c)] =
            tracer.Trace(raster.Corner(u, v), std::min(u, region.x + region.width - 1),
                         std::min(v, region.y + region.height - 1));
      }
    };
    trace_corner_row(region.y, top);
    for (int v = region.y; v < region.y + region.height; ++v) {
      trace_corner_row(v + 1, bottom);
      float* out = radiance.ptr<float>(v);
      const float* back = background.ptr<float>(v);
      for (int c = 0; c < region.width; ++c) {
        const int u = region.x + c;
        const Sample& s00 = top[static_cast<std::size_t>(c)];
        const Sample& s10 = top[static_cast<std::size_t>(c + 1)];
        const Sample& s01 = bottom[static_cast<std::size_t>(c)];
        const Sample& s11 = bottom[static_cast<std::size_t>(c + 1)];
        const bool corners_agree = s00.surface == s10.surface && s00.surface == s01.surface &&
                                   s00.surface == s11.surface;
        // Away from the cards (whose coverage is counted at pixel centres), a pixel whose
        // corners see one smooth surface or the background needs no centre sample.
        if (corners_agree && (s00.surface == kBackground || tracer.Smooth(s00.surface)) &&
            !tracer.NearCard(u, v)) {
          if (s00.surface != kBackground) out[u] = 0.25f * (s00.value + s10.value + s01.value + s11.value);
          continue;
        }
        std::uint64_t in_square = 0;
        const Sample centre = tracer.Trace(raster.Inside(u, v, 0.5, 0.5), u, v, &in_square);
        for (std::uint64_t bits = in_square; bits != 0; bits &= bits - 1) {
          const std::size_t i = static_cast<std::size_t>(std::countr_zero(bits));
          ++square_total[i];
          if (centre.surface >> kCellBits == static_cast<int>(i) && centre.surface >= 0) ++square_visible[i];
          if (tracer.Smooth(centre.surface)) ++square_behind_occluder[i];  // a capsule or sphere is nearer
        }
        const int surface = centre.surface;
        if (corners_agree && s00.surface == surface) {
          if (surface == kBackground) continue;  // already the background
          out[u] = tracer.Smooth(surface)
                       ? 0.5f * centre.value + 0.125f * (s00.value + s10.value + s01.value + s11.value)
                       : centre.value;
          continue;
        }
        // An edge crosses the pixel: integrate its area with n x n samples.
        float sum = 0;
        for (int j = 0; j < n; ++j) {
          for (int i = 0; i < n; ++i) {
            const Sample s = tracer.Trace(raster.Inside(u, v, (i + 0.5) / n, (j + 0.5) / n), u, v);
            sum += s.surface == kBackground ? back[u] : s.value;
          }
        }
        out[u] = sum * inv_samples;
      }
      std::swap(top, bottom);
    }
  }

  // Optics and sensor: brightness, blur, noise, quantisation.
  cv::Mat Develop(std::uint64_t seed) {
    if (settings.blur_sigma_px > 0) {
      cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), settings.blur_sigma_px);
    }
    if (settings.noise_sigma > 0) {
      // The mean of two windows of a bank of unit normals at seeded offsets: white Gaussian
      // noise per image for a fraction of the cost of drawing it afresh, read sequentially.
      if (noise_bank.empty()) {
        cv::Mat bank(1, static_cast<int>(kNoiseBank), CV_32F);
        cv::RNG(0x5eed).fill(bank, cv::RNG::NORMAL, 0.0, 1.0);
        noise_bank.assign(bank.ptr<float>(), bank.ptr<float>() + kNoiseBank);
      }
      const std::uint64_t state = Mix(seed);
      const std::size_t o1 = state & (kNoiseBank - 1), o2 = (state >> 32) & (kNoiseBank - 1);
      const float scale = static_cast<float>(settings.noise_sigma / settings.gain / std::sqrt(2.0));
      CV_Assert(radiance.isContinuous());
      float* pixel = radiance.ptr<float>();
      const std::size_t count = radiance.total();
      for (std::size_t i = 0; i < count; ++i) {
        pixel[i] += scale * (noise_bank[(o1 + i) & (kNoiseBank - 1)] + noise_bank[(o2 + i) & (kNoiseBank - 1)]);
      }
    }
    cv::Mat image;
    radiance.convertTo(image, CV_8U, settings.gain, settings.offset);  // rounds and saturates
    return image;
  }
};

StereoRenderer::StereoRenderer(const calibration::StereoRig& rig, const RenderSettings& settings,
                               Background background)
    : impl_(std::make_unique<Impl>(rig, settings, std::move(background))) {}

StereoRenderer::~StereoRenderer() = default;

StereoView StereoRenderer::Render(std::span<const Scene> exposure, const Eigen::Isometry3d& X_BC0,
                                  std::uint64_t noise_seed) {
  if (exposure.empty()) throw std::invalid_argument("StereoRenderer: an exposure needs a scene");
  for (const Scene& scene : exposure) {
    if (scene.targets.size() > static_cast<std::size_t>(kMaxTargets)) {
      throw std::invalid_argument("StereoRenderer: " + std::to_string(scene.targets.size()) +
                                  " targets, at most " + std::to_string(kMaxTargets));
    }
  }
  StereoView view;
  view.left = impl_->RenderCamera(0, exposure, X_BC0, Mix(2 * noise_seed));
  view.right = impl_->RenderCamera(1, exposure, X_BC0 * impl_->rig.X_C0C1(), Mix(2 * noise_seed + 1));
  return view;
}

StereoView StereoRenderer::Render(const Scene& scene, const Eigen::Isometry3d& X_BC0,
                                  std::uint64_t noise_seed) {
  return Render(std::span<const Scene>(&scene, 1), X_BC0, noise_seed);
}

StereoView StereoRenderer::Render(const Scene& scene, std::uint64_t noise_seed) {
  return Render(scene, impl_->rig.X_BC0, noise_seed);
}

const calibration::StereoRig& StereoRenderer::rig() const { return impl_->rig; }
const RenderSettings& StereoRenderer::settings() const { return impl_->settings; }

}  // namespace pointguard::robot_sim
