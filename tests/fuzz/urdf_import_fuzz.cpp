// A URDF, imported as `--model ROBOT.yaml` imports it: urdfdom's parse, then the kinematic
// tree, joint limits, collision geometry (boxes, cylinders, spheres, an OBJ mesh) and the
// sampled collision matrix. The robot file is fixed (a small two-armed robot, the seed's
// names); the fuzzer varies the URDF under it.
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_model/import.h"

namespace {

constexpr const char* kRobotFile = R"(urdf: robot.urdf
rest: {r_elbow: -0.5, l_elbow: -0.5}
hands:
  right: {link: r_hand, tip_xyz: [0, 0, -0.09], avoidance_joints: [r_shoulder, r_elbow]}
  left: {link: l_hand, tip_xyz: [0, 0, -0.09], avoidance_joints: [l_shoulder, l_elbow]}
camera: {link: camera_link, rpy: [-1.5707963268, 0, -1.5707963268], baseline: 0.06}
gaze_joints: []
torso_links: [chest]
collision_samples: 100
collision_seed: 1
)";

// A 0.2 m prism along -z, the mesh a seed's forearm names as meshes/forearm.obj.
constexpr const char* kForearmObj =
    "v -0.03 -0.03 0\nv 0.03 -0.03 0\nv 0.03 0.03 0\nv -0.03 0.03 0\n"
    "v -0.025 -0.025 -0.2\nv 0.025 -0.025 -0.2\nv 0.025 0.025 -0.2\nv -0.025 0.025 -0.2\n"
    "f 1 2 3\nf 1 3 4\nf 5 7 6\nf 5 8 7\nf 1 5 6\nf 1 6 2\nf 2 6 7\nf 2 7 3\nf 3 7 8\nf 3 8 4\nf 4 8 5\nf 4 5 1\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& dir = pointguard::fuzz::ScratchDir();
  static const std::filesystem::path robot_file = [&dir] {
    pointguard::fuzz::WriteFile(dir / "meshes" / "forearm.obj", kForearmObj);
    pointguard::fuzz::WriteFile(dir / "robot.yaml", kRobotFile);
    return dir / "robot.yaml";
  }();
  pointguard::fuzz::WriteFile(dir / "robot.urdf", pointguard::fuzz::Text(data, size));
  try {
    (void)pointguard::robot_model::ImportRobot(robot_file);
  } catch (const std::exception&) {
  }
  return 0;
}
