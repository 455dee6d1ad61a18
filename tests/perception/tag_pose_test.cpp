#include "pointguard/perception/tag_pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/calibration/apriltag_detector.h"

namespace pointguard::perception {
namespace {

const std::filesystem::path kVispTagDir = "/usr/share/visp-images-data/ViSP-images/AprilTag";

// ground_truth_pose.txt: "36h11_id:_<id>" then "tx ty tz tux tuy tuz" (cMo, theta-u).
std::map<int, Eigen::Isometry3d> ReadVispPoses(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot be opened");
  std::map<int, Eigen::Isometry3d> poses;
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(":_");
    if (colon == std::string::npos) continue;
    const int id = std::stoi(line.substr(colon + 2));
    Eigen::Vector3d t, tu;
    if (!std::getline(in, line) ||
        !(std::istringstream(line) >> t.x() >> t.y() >> t.z() >> tu.x() >> tu.y() >> tu.z())) {
      throw std::runtime_error(path.string() + ": tag " + std::to_string(id) + ": no pose line");
    }
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = t;
    if (tu.norm() > 0) X.linear() = Eigen::AngleAxisd(tu.norm(), tu.normalized()).matrix();
    poses[id] = X;
  }
  return poses;
}

TEST(TagPose, VispAprilTagPosesWithin5mmAnd1Degree) {
  const cv::Mat grey = cv::imread((kVispTagDir / "AprilTag.pgm").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty()) << "visp-images-data is a set-up dependency: " << kVispTagDir;
  const std::map<int, Eigen::Isometry3d> truth = ReadVispPoses(kVispTagDir / "ground_truth_pose.txt");
  ASSERT_EQ(truth.size(), 12u);
  calibration::CameraModel camera;
  camera.width_px = grey.cols;
  camera.height_px = grey.rows;
  camera.fu = 615.1674805;
  camera.fv = 615.1675415;
  camera.cu = 312.1889954;
  camera.cv = 243.4373779;
  // ViSP's tag frame is libapriltag's turned half a turn about x (y up, z out of the tag).
  const Eigen::Isometry3d X_TV(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  calibration::AprilTagDetector detector;
  int compared = 0;
  for (const calibration::TagDetection& det : detector.Detect(grey)) {
    const auto X_CT = EstimateTagPoseMono(camera, det.corners_px, 0.053);
    ASSERT_TRUE(X_CT.has_value()) << "no pose for tag " << det.id;
    ASSERT_TRUE(truth.count(det.id)) << "tag " << det.id << " has no ground truth";
    const Eigen::Isometry3d X_CV = *X_CT * X_TV;
    const Eigen::Isometry3d& X_CV_truth = truth.at(det.id);
    const double position_error_m = (X_CV.translation() - X_CV_truth.translation()).norm();
    const double angle_error_rad =
        Eigen::AngleAxisd(X_CV.linear().transpose() * X_CV_truth.linear()).angle();
    EXPECT_LT(position_error_m, 0.005) << "tag " << det.id;
    EXPECT_LT(angle_error_rad, M_PI / 180) << "tag " << det.id;
    ++compared;
  }
  EXPECT_EQ(compared, 12) << "every ground-truth tag must be detected";
}

struct Scene {
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_C0T = Eigen::Isometry3d::Identity();
  double tag_size_m = 0.08;
};

Scene RandomScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Scene s;
  s.X_C0C1.translation() = Eigen::Vector3d(0.1 + 0.03 * u(rng), 0.005 * u(rng), 0.005 * u(rng));
  s.X_C0C1.linear() =
      Eigen::AngleAxisd(0.03, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).matrix();
  s.X_C0T.translation() = Eigen::Vector3d(0.3 * u(rng), 0.2 * u(rng), 0.9 + 0.5 * u(rng));
  // Facing the camera (z into the tag, away from it) within 50 degrees.
  s.X_C0T.linear() =
      Eigen::AngleAxisd(0.9 * u(rng), Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng)).normalized())
          .matrix();
  return s;
}

void Project(const Scene& s, Corners2d& xy0, Corners2d& xy1) {
  const auto p_T = TagCornersInTag(s.tag_size_m);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d p_C0 = s.X_C0T * p_T[k];
    const Eigen::Vector3d p_C1 = s.X_C0C1.inverse() * p_C0;
    xy0[k] = p_C0.head<2>() / p_C0.z();
    xy1[k] = p_C1.head<2>() / p_C1.z();
  }
}

TEST(TagPose, StereoFitOfExactCornersRecoversThePose) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Scene s = RandomScene(rng);
    Corners2d xy0, xy1;
    Project(s, xy0, xy1);
    const auto fit = FitTagPoseStereo(s.X_C0C1, xy0, xy1, 600, 600, s.tag_size_m);
    ASSERT_TRUE(fit.has_value()) << "trial " << trial;
    EXPECT_LT((fit->X_C0T.translation() - s.X_C0T.translation()).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT(Eigen::AngleAxisd(fit->X_C0T.linear().transpose() * s.X_C0T.linear()).angle(), 1e-8);
    EXPECT_LT(fit->rms_px, 1e-6);
  }
}

TEST(TagPose, StereoFitBeatsCornerTriangulationAndItsCovarianceIsCalibrated) {
  // Corner noise of 0.2 px: the fit's centre error must be smaller than that of the mean of
  // the four triangulated corners, and its Mahalanobis distances must average about 3.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.2 / 600);
  double fit_sq = 0, triangulated_sq = 0, mahalanobis_sum = 0;
  const int trials = 400;
  for (int trial = 0; trial < trials; ++trial) {
    const Scene s = RandomScene(rng);
    Corners2d xy0, xy1;
    Project(s, xy0, xy1);
    for (int k = 0; k < 4; ++k) {
      xy0[k] += Eigen::Vector2d(noise(rng), noise(rng));
      xy1[k] += Eigen::Vector2d(noise(rng), noise(rng));
    }
    StereoTagFitSettings settings;
    settings.sigma_floor_px = 0.2;  // the true noise: the covariance is then the Cramer-Rao one
    const auto fit = FitTagPoseStereo(s.X_C0C1, xy0, xy1, 600, 600, s.tag_size_m, settings);
    ASSERT_TRUE(fit.has_value());
    const Eigen::Vector3d e = fit->X_C0T.translation() - s.X_C0T.translation();
    fit_sq += e.squaredNorm();
    mahalanobis_sum += e.dot(fit->covariance_p_C0T.inverse() * e);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      mean += *calibration::TriangulateNormalized(s.X_C0C1, xy0[k], xy1[k]) / 4;
    }
    triangulated_sq += (mean - s.X_C0T.translation()).squaredNorm();
  }
  EXPECT_LT(fit_sq, 0.8 * triangulated_sq) << "the square's geometry must add information";
  EXPECT_NEAR(mahalanobis_sum / trials, 3.0, 0.6) << "covariance must match the scatter";
}

TEST(TagPose, StereoFitRejectsATagBehindTheCameras) {
  Scene s;
  s.X_C0C1.translation() = Eigen::Vector3d(0.1, 0, 0);
  s.X_C0T.translation() = Eigen::Vector3d(0, 0, 1);
  Corners2d xy0, xy1;
  Project(s, xy0, xy1);
  for (auto& xy : xy1) xy.x() += 0.2;  // disparity of the wrong sign: rays meet behind
  EXPECT_FALSE(FitTagPoseStereo(s.X_C0C1, xy0, xy1, 600, 600, s.tag_size_m).has_value());
}

}  // namespace
}  // namespace pointguard::perception
