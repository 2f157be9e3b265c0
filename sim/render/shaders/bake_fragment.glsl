// The terrain's light map: Lambert x the shadow map's verdict at each texel's ground point.
in vec3 world_pos;
in vec3 world_normal;
uniform vec3 sun_dir;
uniform int use_shadow;
uniform mat4 light_vp;
uniform sampler2DShadow shadow_map;
layout(location = 0) out vec4 light;
void main() {
  float l = max(dot(normalize(world_normal), sun_dir), 0.0);
  if (use_shadow != 0 && l > 0.0) {
    vec3 sc = (light_vp * vec4(world_pos, 1.0)).xyz * 0.5 + 0.5;
    l *= texture(shadow_map, vec3(sc.xy, sc.z - 0.0004));
  }
  light = vec4(l, 0.0, 0.0, 1.0);
}
