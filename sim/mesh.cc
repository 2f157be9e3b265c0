#include "sim/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

namespace roverloop::sim {

void Mesh::compute_normals() {
  normals.assign(vertices.size(), Eigen::Vector3f::Zero());
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Eigen::Vector3f& a = vertices[indices[t]];
    const Eigen::Vector3f& b = vertices[indices[t + 1]];
    const Eigen::Vector3f& c = vertices[indices[t + 2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);  // length = twice the area
    for (int k = 0; k < 3; ++k) normals[indices[t + k]] += n;
  }
  for (Eigen::Vector3f& n : normals) {
    const float l = n.norm();
    n = l > 0 ? Eigen::Vector3f(n / l) : Eigen::Vector3f(0, 0, 1);
  }
}

void append_transformed(Mesh& dst, const Mesh& src, const Eigen::Isometry3f& X) {
  const uint32_t base = static_cast<uint32_t>(dst.vertices.size());
  for (size_t i = 0; i < src.vertices.size(); ++i) {
    dst.vertices.push_back(X * src.vertices[i]);
    dst.normals.push_back(X.linear() *
                          (i < src.normals.size() ? src.normals[i] : Eigen::Vector3f::UnitZ()));
  }
  for (uint32_t i : src.indices) dst.indices.push_back(base + i);
}

void append_box(Mesh& m, const Eigen::Vector3f& c, const Eigen::Vector3f& h) {
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const uint32_t base = static_cast<uint32_t>(m.vertices.size());
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3f p = c;
        p[axis] += sign * h[axis];
        p[u] += ((k == 1 || k == 2) ? 1 : -1) * h[u];
        p[v] += (k >= 2 ? 1 : -1) * h[v];
        m.vertices.push_back(p);
        m.normals.push_back(n);
      }
      // (u, v) is right-handed about +axis: counter-clockwise seen from outside for sign > 0
      if (sign > 0)
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      else
        m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    }
}

namespace {

Mesh read_mesh(const std::string& path) {
  Assimp::Importer imp;
  const aiScene* scene =
      imp.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                             aiProcess_GenSmoothNormals | aiProcess_PreTransformVertices);
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0)
    throw std::runtime_error(path + ": assimp cannot read a mesh from it (" +
                             std::string(imp.GetErrorString()) + ")");
  Mesh m;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* am = scene->mMeshes[i];
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      m.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
      m.normals.emplace_back(
          am->HasNormals()
              ? Eigen::Vector3f(am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z)
              : Eigen::Vector3f(0, 0, 1));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      if (am->mFaces[f].mNumIndices != 3) continue;  // points and lines
      for (int k = 0; k < 3; ++k) m.indices.push_back(base + am->mFaces[f].mIndices[k]);
    }
  }
  if (m.indices.empty()) throw std::runtime_error(path + ": the file holds no triangles");
  return m;
}

}  // namespace

Mesh load_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such mesh file");
  // the meshes read before in this process, by path, size and modification time: the episodes
  // a sweep forks from one process, and those the Python API runs, read each file once
  struct Read {
    uintmax_t size;
    fs::file_time_type modified;
    Mesh mesh;
  };
  static std::mutex mutex;
  static std::map<std::string, Read> read;
  const uintmax_t size = fs::file_size(path, ec);
  const fs::file_time_type modified = fs::last_write_time(path, ec);
  const std::lock_guard<std::mutex> lock(mutex);
  const auto it = read.find(path);
  if (it != read.end() && it->second.size == size && it->second.modified == modified)
    return it->second.mesh;
  Mesh m = read_mesh(path);
  read[path] = {size, modified, m};
  return m;
}

void export_meshes(const std::vector<NamedMesh>& meshes, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  const std::string format = ext == ".obj"    ? "obj"
                             : ext == ".glb"  ? "glb2"
                             : ext == ".gltf" ? "gltf2"
                             : ext == ".ply"  ? "ply"
                             : ext == ".stl"  ? "stl"
                                              : "";
  if (format.empty())
    throw std::runtime_error(path + ": unknown export format; use .glb, .gltf, .obj, .ply or .stl");
  // build an aiScene: one mesh and one material per named mesh, all under the root node
  aiScene scene;
  scene.mRootNode = new aiNode("roverloop");
  scene.mNumMeshes = static_cast<unsigned>(meshes.size());
  scene.mMeshes = new aiMesh*[meshes.size()];
  scene.mNumMaterials = static_cast<unsigned>(meshes.size());
  scene.mMaterials = new aiMaterial*[meshes.size()];
  scene.mRootNode->mNumMeshes = scene.mNumMeshes;
  scene.mRootNode->mMeshes = new unsigned[meshes.size()];
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& src = meshes[i].mesh;
    auto* mat = new aiMaterial();
    const aiColor3D col(meshes[i].colour.x(), meshes[i].colour.y(), meshes[i].colour.z());
    mat->AddProperty(&col, 1, AI_MATKEY_COLOR_DIFFUSE);
    const aiString name(meshes[i].name);
    mat->AddProperty(&name, AI_MATKEY_NAME);
    scene.mMaterials[i] = mat;
    auto* m = new aiMesh();
    m->mName = aiString(meshes[i].name);
    m->mMaterialIndex = static_cast<unsigned>(i);
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = static_cast<unsigned>(src.vertices.size());
    m->mVertices = new aiVector3D[m->mNumVertices];
    m->mNormals = new aiVector3D[m->mNumVertices];
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      m->mVertices[v] = aiVector3D(src.vertices[v].x(), src.vertices[v].y(), src.vertices[v].z());
      const Eigen::Vector3f n = v < src.normals.size() ? src.normals[v] : Eigen::Vector3f(0, 0, 1);
      m->mNormals[v] = aiVector3D(n.x(), n.y(), n.z());
    }
    m->mNumFaces = static_cast<unsigned>(src.triangles());
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      m->mFaces[f].mNumIndices = 3;
      m->mFaces[f].mIndices =
          new unsigned[3]{src.indices[3 * f], src.indices[3 * f + 1], src.indices[3 * f + 2]};
    }
    scene.mMeshes[i] = m;
    scene.mRootNode->mMeshes[i] = static_cast<unsigned>(i);
  }
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, path) != AI_SUCCESS)
    throw std::runtime_error(path + ": assimp could not write it (" +
                             std::string(exporter.GetErrorString()) + ")");
}

}  // namespace roverloop::sim
