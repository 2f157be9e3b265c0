// A triangle mesh in world or body coordinates, the common currency of physics, rendering and
// export.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace roverloop::sim {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  // per vertex
  std::vector<uint32_t> indices;         // triangles, counter-clockwise seen from outside
  size_t triangles() const { return indices.size() / 3; }
  void compute_normals();  // area-weighted vertex normals
};

// Appends `src` moved by X (vertices and normals) to `dst`.
void append_transformed(Mesh& dst, const Mesh& src, const Eigen::Isometry3f& X);

// An axis-aligned box (flat-shaded), appended to `m`.
void append_box(Mesh& m, const Eigen::Vector3f& centre, const Eigen::Vector3f& half);

// Loads the first meshes of a file with assimp (OBJ, glTF/GLB, PLY, ...), merged, triangulated.
// A file read before in this process, unchanged since (size and modification time), is not read
// again. Throws std::runtime_error naming the file and what is wrong.
Mesh load_mesh(const std::string& path);

struct NamedMesh {
  std::string name;
  Mesh mesh;
  Eigen::Vector3f colour{0.6f, 0.6f, 0.6f};
};
// Writes meshes (already in world coordinates) with assimp; format from the extension
// (.obj, .glb, .gltf, .ply, .stl). Throws std::runtime_error on failure.
void export_meshes(const std::vector<NamedMesh>& meshes, const std::string& path);

}  // namespace roverloop::sim
