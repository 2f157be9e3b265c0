// Pass 1's output per pixel: (light, material, depth along the optical axis, id); gl_FragCoord.w
// is 1 / depth. TERRAIN: the terrain's light comes from the light map in pass 2 instead.
#ifndef TERRAIN
in float light;
flat in float id;
uniform float material;
#endif
layout(location = 0) out vec4 surface;
void main() {
#ifdef TERRAIN
  surface = vec4(0.0, 0.0, 1.0 / gl_FragCoord.w, 0.0);
#else
  surface = vec4(light, material, 1.0 / gl_FragCoord.w, id);
#endif
}
