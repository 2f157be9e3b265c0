// Pass 2: regolith and rock look from the surface texture: multi-scale value noise on the world
// position, pebbles, the baked sun light, sky ambient, dust haze; the sky from the zenith colour
// to the dusty horizon. Band-limited like a camera that integrates light over each pixel: every
// texture component is faded to its mean where the pixel's footprint no longer resolves it, so
// the far ground is smooth instead of shimmering from frame to frame (docs/camera.md).
uniform sampler2D surface;  // pass 1's (depth, code)
uniform float rover_id;     // the rover's instance id (the other ids: terrain 0, rocks 1 .. n)
uniform sampler2D light_map;
uniform vec4 light_map_xy;  // world xy -> texture coordinates: scale xy, offset xy
uniform float light_map_px; // its side in texels
uniform mat3 ray_of_pixel;  // (u, v, 1) -> the world ray through pixel (u, v), camera z = 1
uniform float pixel_rad;    // one pixel's angle (1 / fx)
uniform vec3 eye;
uniform vec3 sun_dir;
uniform float sun_lit;      // 1 / max(sun_dir.z, 0.05): a pebble's light against the ground's
uniform vec2 sun_away;      // a pebble's shadow offset per unit of its radius, away from the sun
uniform vec3 albedo[3];     // by material
uniform vec3 zenith;
uniform vec3 horizon;       // also the colour the haze fades to
uniform float haze;
uniform vec2 fade;          // a component fades out as its cells shrink from fade.x to fade.y px
uniform float fade_per_px;  // 1 / (fade.x - fade.y)
layout(location = 0) out vec4 colour;
// 2-D value noise on the world position projected along a slant (so that the vertical faces of
// rocks are textured too): four hashes per octave instead of a 3-D noise's eight
float hash(vec2 p) { p = fract(p * vec2(0.3183099, 0.3678794) + 0.1); p *= 17.0;
  return fract(p.x * p.y * (p.x + p.y)); }
float vnoise(vec2 x) {
  vec2 i = floor(x); vec2 f = fract(x); f = f * f * (3.0 - 2.0 * f);
  return mix(mix(hash(i), hash(i + vec2(1, 0)), f.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), f.x), f.y);
}
// how much of a component with cells of `cell` (m) survives a footprint of 1 / per_m (m): 1 while
// a cell spans fade.x pixels or more, 0 under fade.y
float keep(float cell, float per_m) {
  float x = clamp((cell * per_m - fade.y) * fade_per_px, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);  // smoothstep(fade.y, fade.x, ...), its division taken out
}
// One layer of pebbles: in some cells of side `cell` (a share `density`), a dome of radius
// 0.12-0.24 cell, lit on its sunward side, dark on the other, with a shadow on the ground beyond
// it. Returns the factor on the direct light; 1 where there is no pebble or it is not resolved.
float pebbles(vec2 q, float cell, float density, float w, float per_m, float salt) {
  float k = keep(2.0 * 0.12 * cell, per_m);
  if (k <= 0.0) return 1.0;
  vec2 c = floor(q / cell) + salt;
  if (hash(c) > density) return 1.0;
  float r = 0.12 + 0.12 * hash(c + 5.3);
  vec2 d = fract(q / cell) - (0.3 + 0.4 * vec2(hash(c + 11.1), hash(c + 23.7)));
  float e = w / cell;  // the footprint in cell units: edges are smoothed over it
  float rr = length(d);
  float inside = smoothstep(r + 0.5 * e, r - 0.5 * e, rr);
  vec3 n = vec3(d / r, sqrt(max(0.0, 1.0 - dot(d, d) / (r * r))));
  float lit = max(dot(normalize(n), sun_dir), 0.0) * sun_lit;
  vec2 away = sun_away * r;
  float shadow = smoothstep(r + 0.5 * e, r - 0.5 * e, length(d + away)) * (1.0 - inside);
  return mix(1.0, mix(1.0 - 0.5 * shadow, lit, inside), k);
}
#ifdef SKY
// the sky's pixels (those pass 1 left at the far depth): no surface to shade
void main() {
  vec3 ray = ray_of_pixel * vec3(gl_FragCoord.xy - 0.5, 1.0);
  float up = max(0.0, ray.z / length(ray));
  colour = vec4(mix(zenith, horizon, exp(-up / 0.2)) / 255.0, 1.0);
}
#else
void main() {
  vec2 s = texelFetch(surface, ivec2(gl_FragCoord.xy), 0).rg;  // (depth, id + light / 2)
  float depth = s.x, id = floor(s.y);
  vec3 ray = ray_of_pixel * vec3(gl_FragCoord.xy - 0.5, 1.0);
  vec3 world_pos = eye + depth * ray;
  int material = id == 0.0 ? 0 : (id == rover_id ? 2 : 1);
  bool rock = material == 1;
  // the texture's plane: the ground's along a slant; on a rock, the world plane most nearly
  // parallel to its (flat-shaded) face, whose normal the screen derivatives give, so that a
  // steep face is not textured by stretched cells
  vec3 face = abs(cross(dFdx(world_pos), dFdy(world_pos)));
  vec2 q_face = face.z >= max(face.x, face.y) ? world_pos.xy
              : (face.x >= face.y ? world_pos.yz : world_pos.xz);
  // (a rock's texture is that of the regolith at a third of the scale: rocks are small, and
  // their mottling lies at the scale of centimetres)
  vec2 q = rock ? 3.0 * q_face : world_pos.xy + world_pos.z * vec2(0.61, 0.37);
  // the pixel's footprint on the texture (m): the longer of its two screen steps, at most what a
  // surface seen at 3 degrees would give (a step across an edge is not a footprint)
  float dist = depth * length(ray);  // from the eye (m)
  float along = dist * pixel_rad;
  float wa = length(dFdx(q)), wb = length(dFdy(q));
  float w = min(sqrt(wa * wb), 20.0 * along);
  w = max(w, along);
  float per_m = 1.0 / w;
  float light = material == 0
      ? textureLod(light_map, world_pos.xy * light_map_xy.xy + light_map_xy.zw,
                   max(0.0, log2(w * light_map_xy.x * light_map_px))).r
      : 2.0 * (s.y - id);
  // octaves an octave apart from 50 cm down to 4 mm cells, each faded where the pixel does not
  // resolve it: at every distance some texture lies at the scale of a few pixels
  float t = 0.5, cell = 0.5, amp = 0.3;
  for (int i = 0; i < 7; ++i) {
    float k = keep(cell, per_m);
    t += amp * k * (vnoise(q / cell + float(i) * 7.3) - 0.5);  // (+0 where not resolved)
    cell *= 0.5;
    amp *= 0.82;
  }
  // the regolith's pebbles; on rocks, the knobs and clasts of a rough face at a finer scale
  // (what gives a rock face corners); none on the rover
  vec2 cells = rock ? vec2(0.3, 0.12) : vec2(0.10, 0.04);
  vec2 share = material == 0 ? vec2(0.08, 0.25) : (rock ? vec2(0.35, 0.35) : vec2(0.0));
  float direct = pebbles(q, cells.x, share.x, w, per_m, 0.0) *
                 pebbles(q, cells.y, share.y, w, per_m, 17.0);
  // rock faces are mottled more strongly than the regolith (dust in their hollows)
  float contrast = rock ? 1.2 : 0.7;
  vec3 a = albedo[material] * (1.0 + contrast * (t - 0.5));
  vec3 c = a * (0.25 * horizon / 200.0 + 1.1 * light * direct) * 255.0;
  float fog = 1.0 - exp(-haze * dist / 100.0);
  colour = vec4(mix(c, horizon, fog) / 255.0, 1.0);
}
#endif
