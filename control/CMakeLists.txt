# control/: robot model, kinematics, capsule/sphere distance, CA + WBM controllers, blending,
# target trajectories. Eigen only.
# The 200 Hz step must not allocate: Eigen's runtime malloc guard is compiled in wherever
# control's headers are seen, so tests can switch allocation off around Step().
pointguard_add_library(control DEPENDS Eigen3::Eigen DEFINITIONS EIGEN_RUNTIME_NO_MALLOC
  PCH <Eigen/Core> <Eigen/Geometry>)
