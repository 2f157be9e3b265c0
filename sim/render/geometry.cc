#include "sim/render/geometry.h"

namespace roverloop::sim::render {

GlDraw upload(std::vector<float> v, const std::vector<uint32_t>& idx) {
  GlDraw d;
  glGenVertexArrays(1, &d.vao);
  glBindVertexArray(d.vao);
  glGenBuffers(1, &d.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, d.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &d.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(uint32_t)),
               idx.data(), GL_STATIC_DRAW);
  const int sizes[] = {3, 3, 1, 1};
  size_t offset = 0;
  for (GLuint a = 0; a < 4; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float),
                          reinterpret_cast<void*>(offset * sizeof(float)));
    offset += static_cast<size_t>(sizes[a]);
  }
  d.count = static_cast<GLsizei>(idx.size());
  d.vertices = std::move(v);
  return d;
}

void push_vertex(std::vector<float>& v, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                 float id) {
  v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), id, 1.f});
}

GlDraw build_mesh(const Mesh& m, float id) {
  std::vector<float> v;
  for (size_t i = 0; i < m.vertices.size(); ++i)
    push_vertex(v, m.vertices[i], i < m.normals.size() ? m.normals[i] : Eigen::Vector3f(0, 0, 1),
                id);
  return upload(v, m.indices);
}

void release(SceneGeometry& scene) {
  for (GlDraw* d : {&scene.terrain, &scene.rocks, &scene.rover}) {
    glDeleteVertexArrays(1, &d->vao);
    glDeleteBuffers(1, &d->vbo);
    glDeleteBuffers(1, &d->ibo);
  }
  scene = {};
}

void draw_range(const Range& r) {
  if (r.count)
    glDrawElements(GL_TRIANGLES, r.count, GL_UNSIGNED_INT,
                   reinterpret_cast<void*>(r.first * sizeof(uint32_t)));
}

}  // namespace roverloop::sim::render
