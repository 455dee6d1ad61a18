# perception/: frame sources (dataset, camera, sim), AprilTag stereo detection, triangulation, tracking.
pointguard_add_library(perception DEPENDS pointguard::calibration pointguard::datasets apriltag::apriltag apriltag::apriltag-utils ${OpenCV_LIBS}
  PCH <Eigen/Dense> <Eigen/Geometry> <opencv2/core.hpp>)
pointguard_unity_build(pointguard_perception)
