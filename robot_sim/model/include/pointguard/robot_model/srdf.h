#pragma once
// The parts of an SRDF the importer reads (tinyxml2): disable_collisions and group_states.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pointguard/robot_model/collision_matrix.h"

namespace pointguard::robot_model {

struct Srdf {
  std::filesystem::path file;
  std::vector<NamePair> disabled;  // link names, as written
  // group_state name -> joint -> values (one for a 1-DOF joint, 7 for a floating root: x y z qx qy qz qw)
  std::map<std::string, std::map<std::string, std::vector<double>>> group_states;
};

// Throws RobotFileError naming the file (and line) for a missing or malformed SRDF.
Srdf ReadSrdf(const std::filesystem::path& file);

}  // namespace pointguard::robot_model
