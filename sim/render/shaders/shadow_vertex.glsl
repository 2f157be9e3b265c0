// The sun's view for the baked shadow map: depth only.
layout(location = 0) in vec3 position;
uniform mat4 light_vp;
void main() { gl_Position = light_vp * vec4(position, 1.0); }
