// The terrain's light map, drawn once from above: each vertex lands at its world xy.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 top_view;  // world xy -> the light map
out vec3 world_pos;
out vec3 world_normal;
void main() {
  world_pos = position;
  world_normal = normal;
  gl_Position = top_view * vec4(position.xy, 0.0, 1.0);
}
