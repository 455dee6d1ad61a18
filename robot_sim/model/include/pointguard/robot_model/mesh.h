#pragma once
// Collision meshes (STL, DAE, OBJ, anything assimp reads), as vertices and triangles in the
// mesh file's own frame and units (URDF meshes are in metres).

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace pointguard::robot_model {

class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;      // m
  std::vector<std::array<int, 3>> triangles;  // indices into vertices
};

// Every mesh of the file's scene with its node transforms applied, joined into one. Throws
// MeshError naming the file for a file that is missing, unreadable or has no vertices.
Mesh LoadMesh(const std::filesystem::path& file);

}  // namespace pointguard::robot_model
