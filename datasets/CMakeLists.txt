# datasets/: ASL/EuRoC stereo dataset reader and writer, ground truth.
pointguard_add_library(datasets DEPENDS pointguard::calibration yaml-cpp PkgConfig::libdeflate)
pointguard_unity_build(pointguard_datasets)
