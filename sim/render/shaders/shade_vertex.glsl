// Pass 2: one triangle that covers the view (no vertex buffer), at the far depth (1), so that
// the depth test against pass 1's depth tells the ground's pixels (nearer) from the sky's.
void main() {
  vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
  gl_Position = vec4(corner, 1.0, 1.0);
}
