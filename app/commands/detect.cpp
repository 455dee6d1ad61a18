// `pointguard detect IMAGE...`: AprilTag detections as JSON lines (one per image).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "pointguard/app/command.h"
#include "pointguard/perception/detect_images.h"

namespace {

struct DetectOptions {
  std::vector<std::filesystem::path> images;
  pointguard::calibration::AprilTagDetectorSettings settings;  // libapriltag's defaults
};

const bool kDetectRegistered = pointguard::app::RegisterCommand(
    "detect", "AprilTag detections of images as JSON lines", [](CLI::App& cmd) {
      auto opts = std::make_shared<DetectOptions>();
      auto& s = opts->settings;
      cmd.add_option("images", opts->images, "image files (any format OpenCV reads)")
          ->required();
      cmd.add_option("--family", s.family, "tag family: tag36h11, tag25h9, tag16h5, tagStandard41h12")
          ->capture_default_str();
      cmd.add_option("--decimate", s.quad_decimate,
                     "quad search on an image decimated by this factor (1 = full resolution)")
          ->capture_default_str();
      cmd.add_option("--blur", s.quad_sigma,
                     "Gaussian blur sigma [px] of the image used for the quad search (0 = none)")
          ->capture_default_str();
      cmd.add_option("--refine-edges", s.refine_edges,
                     "snap quad edges to strong gradients at full resolution (true/false)")
          ->capture_default_str();
      cmd.add_option("--sharpening", s.decode_sharpening, "sharpening of the decoded payload")
          ->capture_default_str();
      cmd.add_option("--threads", s.nthreads, "worker threads per detection")->capture_default_str();
      cmd.add_option("--max-hamming", s.max_hamming, "bit errors the decoder corrects (0..3)")
          ->capture_default_str();
      return [opts] {
        return pointguard::perception::DetectImages(opts->images, opts->settings, std::cout,
                                                    std::cerr);
      };
    });

}  // namespace
