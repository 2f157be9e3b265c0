// Pass 1's output per pixel: (depth along the optical axis, code), two floats; gl_FragCoord.w
// is 1 / depth. The code is the instance id plus half the baked sun light (Lambert x shadow, in
// 0 .. 1) as its fraction, so that the id is its integer part: the id tells the material
// (terrain 0, rocks 1 .. n, the rover), and two channels instead of four halve what llvmpipe
// writes for every covered pixel. TERRAIN: the terrain's light comes from the light map in
// pass 2, so its code is its id, 0.
#ifndef TERRAIN
in float light;
flat in float id;
#endif
layout(location = 0) out vec2 surface;
void main() {
#ifdef TERRAIN
  surface = vec2(1.0 / gl_FragCoord.w, 0.0);
#else
  surface = vec2(1.0 / gl_FragCoord.w, id + 0.5 * clamp(light, 0.0, 1.0));
#endif
}
