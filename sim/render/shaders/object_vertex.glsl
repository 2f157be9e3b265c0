// Pass 1, rocks and the rover: the baked sun light (Lambert x the per-vertex shadow factor) and
// the instance id go to the surface pass.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float instance;
layout(location = 3) in float shade;  // baked shadow factor: 1 lit, 0 in another rock's shadow
uniform mat4 model;
uniform mat4 view_projection;
uniform vec3 sun_dir;
out float light;  // Lambert x shadow
flat out float id;
void main() {
  vec4 w = model * vec4(position, 1.0);
  light = max(dot(mat3(model) * normal, sun_dir), 0.0) * shade;
  id = instance;
  gl_Position = view_projection * w;
}
