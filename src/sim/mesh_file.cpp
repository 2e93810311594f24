// Mesh files through assimp (ObjectSpec::mesh).
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <filesystem>
#include <limits>

#include "neurodyn/core/error.h"
#include "neurodyn/sim/mesh.h"

namespace neurodyn::sim {

std::vector<Part> loadMeshFile(const std::string& path, double scale, const cv::Vec3f& colour,
                               Eigen::Vector3d* size, std::string* texture) {
  Assimp::Importer imp;
  const aiScene* sc = imp.ReadFile(path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                             aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (!sc || !sc->mRootNode) throw Error(path + ": assimp cannot read it: " + imp.GetErrorString());
  Part part;
  part.colour = colour;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* mesh = sc->mMeshes[m];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const Eigen::Vector3d p(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
      lo = lo.cwiseMin(p * scale);
      hi = hi.cwiseMax(p * scale);
    }
  }
  if (!(hi.x() >= lo.x())) throw Error(path + ": no vertices");
  const Eigen::Vector3d shift(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  std::string tex;
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* mesh = sc->mMeshes[m];
    const aiMaterial* mat = sc->mMaterials[mesh->mMaterialIndex];
    aiString t;
    if (tex.empty() && mat->GetTexture(aiTextureType_DIFFUSE, 0, &t) == AI_SUCCESS) {
      std::filesystem::path f(t.C_Str());
      tex = (f.is_absolute() ? f : std::filesystem::path(path).parent_path() / f).string();
    }
    aiColor4D d;
    if (m == 0 && aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &d) == AI_SUCCESS)
      part.colour = {float(d.r), float(d.g), float(d.b)};
    const auto base = static_cast<std::uint32_t>(part.mesh.vertices());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      part.mesh.pos.insert(part.mesh.pos.end(), {float(p.x * scale + shift.x()), float(p.y * scale + shift.y()),
                                                 float(p.z * scale + shift.z())});
      const aiVector3D n = mesh->HasNormals() ? mesh->mNormals[v] : aiVector3D(0, 0, 1);
      part.mesh.normal.insert(part.mesh.normal.end(), {n.x, n.y, n.z});
      const aiVector3D uv = mesh->HasTextureCoords(0) ? mesh->mTextureCoords[0][v] : aiVector3D(0, 0, 0);
      part.mesh.uv.insert(part.mesh.uv.end(), {uv.x, uv.y});
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f)
      if (mesh->mFaces[f].mNumIndices == 3)
        for (int k = 0; k < 3; ++k) part.mesh.index.push_back(base + mesh->mFaces[f].mIndices[k]);
  }
  if (part.mesh.index.empty()) throw Error(path + ": no triangles");
  part.textured = !tex.empty();
  if (size) *size = hi - lo;
  if (texture) *texture = tex;
  return {part};
}

}  // namespace neurodyn::sim
