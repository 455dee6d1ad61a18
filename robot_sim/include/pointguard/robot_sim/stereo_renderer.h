#pragma once
// A synthetic stereo camera: renders what a calibrated rig sees of planar AprilTag targets,
// the robot's own capsules and spheres (shaded occluders) and a textured room (a wall ahead
// and the floor), with the ground truth of every target in every image.
//
// Geometry is ray cast per sample in each camera's optical frame, so depth order between
// tags and occluders is exact and lens distortion is the rig's own (rays come from
// CameraModel::PixelToNormalized, true corners from CameraModel::Project). Anti-aliasing is
// adaptive and area-correct: a pixel whose four corners and centre see the same surface
// (one tag cell, one capsule, the background) takes that surface's value; any other pixel
// is integrated with n x n samples. Pixel centres are at integer coordinates (OpenCV).
//
// Frames: B the robot base, C0/C1 the left/right optical frames, T a tag: origin at the tag
// centre, x along the bitmap's columns, y along its rows (down), z = x cross y into the card;
// the printed face looks along -z.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/datasets/euroc_dataset.h"  // datasets::Visibility

namespace pointguard::robot_sim {

// A square AprilTag card: the tag (tag_size_m at its outer black edge, RenderSettings) on
// a white card that adds the quiet zone.
struct TagTarget {
  int id = 0;                                            // id in the renderer's family
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();  // tag frame T in B
};

// A shaded sphere (p_BA == p_BB) or capsule (the points within `radius` of segment AB).
struct Occluder {
  Eigen::Vector3d p_BA = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d p_BB = Eigen::Vector3d::Zero();  // [m]
  double radius = 0;                               // [m]
  double albedo = 0.75;                            // diffuse reflectance in [0, 1]
};

struct Scene {
  std::vector<TagTarget> targets;
  std::vector<Occluder> occluders;
};

// The room behind the targets: a vertical wall facing the robot and the floor (z = 0).
// Textures repeat mirrored, so any size tiles without seams.
struct Background {
  cv::Mat wall;             // CV_8UC1; empty = uniform grey
  cv::Mat floor;            // CV_8UC1; empty = uniform grey
  double wall_x_m = 2.5;    // the wall is the plane x = wall_x_m in B
  double texel_m = 0.0045;  // edge of one texture pixel on the wall and floor [m]
};

// A procedural texture (multi-scale smoothed noise), the same for the same seed.
cv::Mat ProceduralTexture(cv::Size size, std::uint64_t seed);
// The wall is `photo` (a real photograph, e.g. opencv-doc's building.jpg) when it can be read,
// otherwise procedural; the floor is procedural. Deterministic for a given seed.
Background MakeBackground(const std::filesystem::path& photo, std::uint64_t seed);
// opencv-doc's examples/data/building.jpg (it may be absent: MakeBackground then falls back).
std::filesystem::path DefaultBackgroundPhoto();

struct RenderSettings {
  std::string tag_family = "tag36h11";
  double tag_size_m = 0.08;   // outer black border edge [m]
  int quiet_zone_cells = 1;   // white card cells beyond libapriltag's bitmap (which ends white)
  int supersampling = 4;      // n: n x n samples in pixels that straddle an edge (1..16)
  double tag_black = 30;      // grey level of the tag's black print under the nominal light
  double tag_white = 215;     // grey level of white paper under the nominal light
  double gain = 1.0;          // brightness: grey = gain * radiance + offset
  double offset = 0.0;        // [grey levels]
  double blur_sigma_px = 0;   // Gaussian blur of the optics [px]; 0 = none
  double noise_sigma = 0;     // additive Gaussian sensor noise [grey levels]; 0 = none
};

// Throws std::invalid_argument naming the field and value when a setting is out of range.
void ValidateRenderSettings(const RenderSettings& settings);

// What one camera sees of one target.
// Invariant: corners_px[k] = camera.Project(X_CT * TagCorners(tag_size_m)[k]) (NaN when that
// corner is behind the camera); visible_fraction in [0, 1] is the share of the pixel centres
// inside the black square at which the tag is the nearest surface (0 when out of view), and
// occluder_fraction <= 1 - visible_fraction the share at which an Occluder is (the robot's own
// body, as opposed to another card): occluder_fraction > 0 is "hidden by the robot".
struct TargetView {
  int id = 0;
  datasets::Visibility visibility = datasets::Visibility::kOutOfView;
  double visible_fraction = 0;
  double occluder_fraction = 0;
  std::array<Eigen::Vector2d, 4> corners_px{};
};

struct CameraView {
  cv::Mat image;                    // CV_8UC1 of the camera's resolution
  std::vector<TargetView> targets;  // in the order of Scene::targets
};

struct StereoView {
  CameraView left, right;  // cam0, cam1
};

// The black border's corners in the tag frame, in libapriltag's order: tag coordinates
// (-1,+1), (+1,+1), (+1,-1), (-1,-1) scaled by tag_size/2 (counter-clockwise in the image).
std::array<Eigen::Vector3d, 4> TagCorners(double tag_size_m);

// Not thread-safe (it caches per camera); use one renderer per thread.
class StereoRenderer {
 public:
  // Throws std::invalid_argument for invalid settings or an unknown tag family.
  StereoRenderer(const calibration::StereoRig& rig, const RenderSettings& settings,
                 Background background);
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  // Renders both cameras with the left camera at X_BC0 and the right at X_BC0 * X_C0C1
  // (a moving head passes its current X_BC0). `noise_seed` makes the sensor noise
  // reproducible. Throws std::out_of_range for a tag id outside the family.
  StereoView Render(const Scene& scene, const Eigen::Isometry3d& X_BC0, std::uint64_t noise_seed);
  // The same with the rig's own X_BC0.
  StereoView Render(const Scene& scene, std::uint64_t noise_seed);
  // Motion blur: the mean of the scenes sampled over one exposure (all with the same targets
  // in the same order), with the ground truth of the middle one, exposure[size / 2].
  // Throws std::invalid_argument for an empty exposure.
  StereoView Render(std::span<const Scene> exposure, const Eigen::Isometry3d& X_BC0,
                    std::uint64_t noise_seed);

  const calibration::StereoRig& rig() const;
  const RenderSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pointguard::robot_sim
