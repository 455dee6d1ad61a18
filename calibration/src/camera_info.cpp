#include "pointguard/calibration/camera_info.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "yaml_util.h"

namespace pointguard::calibration {

namespace {

template <int Rows, int Cols>
void WriteMatrix(std::ostringstream& out, const std::string& name, const cv::Matx<double, Rows, Cols>& m) {
  out << name << ":\n  rows: " << Rows << "\n  cols: " << Cols << "\n  data: [";
  for (int i = 0; i < Rows * Cols; ++i) out << (i > 0 ? ", " : "") << FormatDouble(m.val[i]);
  out << "]\n";
}

template <int Rows, int Cols>
cv::Matx<double, Rows, Cols> ReadMatrix(const YamlFile& file, const std::string& field) {
  int cols = Cols;
  const std::vector<double> data = file.Matrix(file.root(), field, Rows, &cols);
  cv::Matx<double, Rows, Cols> m;
  for (int i = 0; i < Rows * Cols; ++i) m.val[i] = data[static_cast<std::size_t>(i)];
  return m;
}

}  // namespace

CameraInfo MakeCameraInfo(const std::string& camera_name, const CameraModel& camera,
                          const cv::Matx33d& R, const cv::Matx34d& P) {
  CameraInfo info;
  info.camera_name = camera_name;
  info.image_width = camera.width_px;
  info.image_height = camera.height_px;
  info.K = camera.K();
  info.D = {camera.distortion[0], camera.distortion[1], camera.distortion[2], camera.distortion[3], 0.0};
  info.R = R;
  info.P = P;
  return info;
}

std::array<CameraInfo, 2> MakeStereoCameraInfo(const StereoRig& rig,
                                               const StereoRectification& rectification,
                                               const std::string& left_name,
                                               const std::string& right_name) {
  return {MakeCameraInfo(left_name, rig.cam0, rectification.R0, rectification.P0),
          MakeCameraInfo(right_name, rig.cam1, rectification.R1, rectification.P1)};
}

CameraModel ToCameraModel(const CameraInfo& info, const std::string& source) {
  const auto fail = [&](const std::string& field, const std::string& what) {
    return std::runtime_error(source + ": " + field + ": " + what);
  };
  if (info.distortion_model != "plumb_bob") {
    throw fail("distortion_model", "'" + info.distortion_model + "', expected 'plumb_bob'");
  }
  if (info.D.size() != 4 && info.D.size() != 5) {
    throw fail("distortion_coefficients", std::to_string(info.D.size()) + " values, expected 5");
  }
  if (info.D.size() == 5 && info.D[4] != 0.0) {
    throw fail("distortion_coefficients[4]", FormatDouble(info.D[4]) +
                                                 ": k3 is not 0; the radial-tangential model has none");
  }
  CameraModel camera;
  camera.width_px = info.image_width;
  camera.height_px = info.image_height;
  camera.fu = info.K(0, 0);
  camera.fv = info.K(1, 1);
  camera.cu = info.K(0, 2);
  camera.cv = info.K(1, 2);
  for (std::size_t i = 0; i < 4; ++i) camera.distortion[i] = info.D[i];
  return camera;
}

void WriteCameraInfoYaml(const std::filesystem::path& path, const CameraInfo& info) {
  std::ostringstream out;
  out << "image_width: " << info.image_width << "\n"
      << "image_height: " << info.image_height << "\n"
      << "camera_name: " << YamlScalar(info.camera_name) << "\n";
  WriteMatrix(out, "camera_matrix", info.K);
  out << "distortion_model: " << YamlScalar(info.distortion_model) << "\n"
      << "distortion_coefficients:\n  rows: 1\n  cols: " << info.D.size() << "\n  data: [";
  for (std::size_t i = 0; i < info.D.size(); ++i) out << (i > 0 ? ", " : "") << FormatDouble(info.D[i]);
  out << "]\n";
  WriteMatrix(out, "rectification_matrix", info.R);
  WriteMatrix(out, "projection_matrix", info.P);
  WriteTextFile(path, out.str());
}

CameraInfo ReadCameraInfoYaml(const std::filesystem::path& path) {
  const YamlFile file(path);
  const YAML::Node& root = file.root();
  CameraInfo info;
  info.image_width = file.Int(root, "image_width");
  info.image_height = file.Int(root, "image_height");
  if (info.image_width <= 0) throw file.Error("image_width", std::to_string(info.image_width) + " is not positive");
  if (info.image_height <= 0) throw file.Error("image_height", std::to_string(info.image_height) + " is not positive");
  info.camera_name = file.String(root, "camera_name");
  info.K = ReadMatrix<3, 3>(file, "camera_matrix");
  if (!(info.K(0, 0) > 0) || !(info.K(1, 1) > 0)) {
    throw file.Error("camera_matrix", "focal lengths " + FormatDouble(info.K(0, 0)) + ", " +
                                          FormatDouble(info.K(1, 1)) + " are not positive");
  }
  info.distortion_model = file.String(root, "distortion_model");
  int cols = -1;
  info.D = file.Matrix(root, "distortion_coefficients", 1, &cols);
  info.R = ReadMatrix<3, 3>(file, "rectification_matrix");
  const double orthogonality = cv::norm(info.R.t() * info.R - cv::Matx33d::eye());
  if (orthogonality > 1e-6 || std::abs(cv::determinant(info.R) - 1.0) > 1e-6) {
    throw file.Error("rectification_matrix", "not a rotation (|R^T R - I| = " +
                                                 FormatDouble(orthogonality) + ", det " +
                                                 FormatDouble(cv::determinant(info.R)) + ")");
  }
  info.P = ReadMatrix<3, 4>(file, "projection_matrix");
  return info;
}

}  // namespace pointguard::calibration
