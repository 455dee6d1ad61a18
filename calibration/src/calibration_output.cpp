#include "pointguard/calibration/calibration_output.h"

#include "pointguard/calibration/camera_info.h"
#include "pointguard/calibration/sensor_yaml.h"
#include "yaml_util.h"

namespace pointguard::calibration {

namespace {

nlohmann::ordered_json CameraJson(const CameraModel& camera) {
  return {{"resolution", {camera.width_px, camera.height_px}},
          {"intrinsics", {camera.fu, camera.fv, camera.cu, camera.cv}},
          {"distortion_model", "radial-tangential"},
          {"distortion_coefficients", camera.distortion}};
}

}  // namespace

nlohmann::ordered_json CalibrationReportJson(const CalibrationBoard& board,
                                     const StereoCalibrationResult& result) {
  nlohmann::ordered_json report;
  report["board"] = board.Describe();
  report["rms_px"] = result.rms_px;
  report["rms_mono_px"] = {result.rms_left_mono_px, result.rms_right_mono_px};
  report["rectified_epipolar_px"] = result.rectified_epipolar_px;
  report["baseline"] = result.baseline;
  report["baseline_unit"] = board.is_chessboard() ? "square_size unit" : "tag_size unit";
  report["views_used"] = result.views_used;
  report["views_total"] = result.views.size();
  nlohmann::ordered_json dropped = nlohmann::ordered_json::array();
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  for (const StereoViewReport& view : result.views) {
    nlohmann::ordered_json entry = {{"left", view.files.left.string()},
                            {"right", view.files.right.string()},
                            {"used", view.used},
                            {"points", view.points}};
    if (view.used) {
      entry["rms_px"] = view.rms_px;
      entry["rms_left_px"] = view.rms_left_px;
      entry["rms_right_px"] = view.rms_right_px;
    } else {
      entry["reason"] = view.drop_reason;
      dropped.push_back({{"left", view.files.left.string()},
                         {"right", view.files.right.string()},
                         {"reason", view.drop_reason}});
    }
    views.push_back(entry);
  }
  report["views_dropped"] = dropped;
  report["views"] = views;
  report["cam0"] = CameraJson(result.rig.cam0);
  report["cam1"] = CameraJson(result.rig.cam1);
  const Eigen::Isometry3d X_C0C1 = result.rig.X_C0C1();
  nlohmann::ordered_json R = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) R.push_back({X_C0C1.linear()(r, 0), X_C0C1.linear()(r, 1), X_C0C1.linear()(r, 2)});
  report["X_C0C1"] = {{"rotation", R},
                      {"translation", {X_C0C1.translation().x(), X_C0C1.translation().y(),
                                       X_C0C1.translation().z()}}};
  return report;
}

void WriteCalibrationOutputs(const std::filesystem::path& dir, const CalibrationBoard& board,
                             const StereoCalibrationResult& result,
                             const CalibrationOutputOptions& options) {
  StereoRig rig = result.rig;
  rig.rate_hz = options.rate_hz;
  WriteStereoRig(dir / "cam0" / "sensor.yaml", dir / "cam1" / "sensor.yaml", rig);
  const auto infos = MakeStereoCameraInfo(rig, result.rectification, options.camera_name + "/left",
                                          options.camera_name + "/right");
  WriteCameraInfoYaml(dir / "cam0" / "camera_info.yaml", infos[0]);
  WriteCameraInfoYaml(dir / "cam1" / "camera_info.yaml", infos[1]);
  WriteTextFile(dir / "calibration.json", CalibrationReportJson(board, result).dump(2) + "\n");
}

}  // namespace pointguard::calibration
