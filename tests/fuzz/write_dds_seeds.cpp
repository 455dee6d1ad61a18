// Writes the DDS fuzz targets' seeds: well-formed CDR (XCDR1, little endian, with the
// encapsulation header) of typical messages, as Cyclone serialises them.
// Usage: fuzz_write_dds_seeds tests/fuzz/corpus
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "pointguard_msgs/msg/Command.h"
#include "pointguard_msgs/msg/Targets.h"
#include "sensor_msgs/msg/JointState.h"

namespace {

void Write(const std::filesystem::path& path, const dds_topic_descriptor_t& descriptor, const void* message) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1);
  dds_stream_write(&os, static_cast<const char*>(message), descriptor.m_ops);
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const char header[4] = {0, 1, 0, 0};  // CDR_LE, no options
  out.write(header, 4);
  out.write(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  std::printf("%s: %u bytes\n", path.c_str(), os.m_index + 4);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  char frame_id[] = "base";
  {
    pointguard_msgs_msg_dds__Target_ targets[2] = {};
    targets[0].id = 0;
    targets[0].hand = 0;
    targets[0].position = {0.35, -0.2, 1.0};
    targets[0].velocity = {0.01, 0, 0};
    targets[0].visible = true;
    targets[0].stamp = {1, 500};
    targets[1] = targets[0];
    targets[1].id = 1;
    targets[1].hand = 1;
    targets[1].position.y = 0.2;
    targets[1].stale_age = 0.2;
    pointguard_msgs_msg_dds__Targets_ m = {};
    m.header.stamp = {1, 500};
    m.header.frame_id = frame_id;
    m.targets._buffer = targets;
    m.targets._length = m.targets._maximum = 2;
    Write(dir / "dds_targets" / "two_targets", pointguard_msgs_msg_dds__Targets__desc, &m);
    m.targets._length = 0;
    Write(dir / "dds_targets" / "empty", pointguard_msgs_msg_dds__Targets__desc, &m);
  }
  {
    pointguard_msgs_msg_dds__Command_ m = {};
    m.header.stamp = {2, 0};
    m.header.frame_id = frame_id;
    m.kind = 2;  // ATTACH_OBJECT
    m.hand = 1;
    m.object_radius = 0.03;
    m.object_length = 0.3;
    Write(dir / "dds_command" / "attach", pointguard_msgs_msg_dds__Command__desc, &m);
    m.kind = 5;  // SET_MANUAL_TARGET
    m.target = {0.4, 0.1, 1.1};
    Write(dir / "dds_command" / "manual_target", pointguard_msgs_msg_dds__Command__desc, &m);
  }
  {
    char joint_a[] = "torso_yaw", joint_b[] = "r_shoulder_pitch", joint_c[] = "l_elbow";
    char* names[3] = {joint_a, joint_b, joint_c};
    double position[3] = {0.1, -0.5, 1.2}, velocity[3] = {0, 0.25, -0.125};
    sensor_msgs_msg_dds__JointState_ m = {};
    m.header.stamp = {3, 5000000};
    m.header.frame_id = frame_id;
    m.name = {3, 3, names, false};
    m.position = {3, 3, position, false};
    m.velocity = {3, 3, velocity, false};
    Write(dir / "dds_joint_state" / "three_joints", sensor_msgs_msg_dds__JointState__desc, &m);
    m.velocity = {0, 0, nullptr, false};
    Write(dir / "dds_joint_state" / "no_velocity", sensor_msgs_msg_dds__JointState__desc, &m);
  }
  return 0;
}
