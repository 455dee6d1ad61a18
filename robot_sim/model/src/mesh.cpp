#include "pointguard/robot_model/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <sstream>

namespace pointguard::robot_model {
namespace {

void Collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent, Mesh& out) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int offset = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: their vertices still count
      out.triangles.push_back({offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                               offset + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) Collect(scene, *node.mChildren[c], X, out);
}

}  // namespace

Mesh LoadMesh(const std::filesystem::path& file) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) throw MeshError(file.string() + ": mesh file not found");
  Assimp::Importer importer;
  // DAE files carry their unit and up axis; assimp applies both to the node transforms, so
  // every format arrives in metres in the file's frame as URDF expects.
  // ValidateDataStructure: assimp's own check that face indices stay inside their mesh, so a
  // malformed file is an error here rather than an out-of-range index in the fit.
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw MeshError(file.string() + ": cannot read the mesh (" + importer.GetErrorString() + ")");
  }
  Mesh mesh;
  Collect(*scene, *scene->mRootNode, aiMatrix4x4(), mesh);
  if (mesh.vertices.empty()) throw MeshError(file.string() + ": the mesh has no vertices");
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      std::ostringstream what;
      what << file.string() << ": vertex " << v << " is not finite (" << mesh.vertices[v].transpose() << ")";
      throw MeshError(what.str());
    }
  }
  return mesh;
}

}  // namespace pointguard::robot_model
