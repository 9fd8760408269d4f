// Grid pass: line segments on the ground plane y = 0, in world coordinates (x, z), each end
// with its colour and alpha (the fade towards the grid's edge is computed per vertex, on the
// CPU: a per-fragment fade cost a third of the pass on llvmpipe). Depth is pulled towards the
// viewer by u_depth_bias (NDC) so the lines win over a floor lying in the same plane, and
// nothing else.
#if defined VERTEX_SHADER
uniform mat4 u_clip_from_world;
uniform float u_depth_bias;
in vec2 in_xz;
in vec4 in_rgba;
out vec4 v_rgba;
void main() {
    v_rgba = in_rgba;
    gl_Position = u_clip_from_world * vec4(in_xz.x, 0.0, in_xz.y, 1.0);
    gl_Position.z -= u_depth_bias * gl_Position.w;
}
#elif defined FRAGMENT_SHADER
in vec4 v_rgba;
out vec4 f_color;
void main() { f_color = v_rgba; }
#endif
