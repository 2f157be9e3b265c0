// Pass 1, terrain: each vertex morphs towards the next coarser level's height as the eye
// nears the distance where that level takes over, so a level switch never pops.
layout(location = 0) in vec3 position;
layout(location = 2) in float coarse_z;    // the next coarser level's height here
layout(location = 3) in float morph_from;  // distance (m) where the morph into it starts
uniform mat4 view_projection;  // world -> GL clip
uniform vec3 eye;
uniform float morph_span;      // the morph ends at morph_from * (1 + morph_span)
void main() {
  float m = clamp((distance(position, eye) - morph_from) / (morph_from * morph_span), 0.0, 1.0);
  gl_Position = view_projection * vec4(position.xy, mix(position.z, coarse_z, m), 1.0);
}
