// Grid pass: lines on the ground plane y = 0, in world coordinates (a, b) = (x, z), fading
// out towards the edge of the grid. Depth is pulled towards the viewer by u_depth_bias (NDC)
// so the lines win over a floor lying in the same plane, and nothing else.
#if defined VERTEX_SHADER
uniform mat4 u_clip_from_world;
uniform float u_depth_bias;
in vec2 in_xz;
in vec4 in_rgba;
out vec2 v_xz;
out vec4 v_rgba;
void main() {
    v_xz = in_xz;
    v_rgba = in_rgba;
    gl_Position = u_clip_from_world * vec4(in_xz.x, 0.0, in_xz.y, 1.0);
    gl_Position.z -= u_depth_bias * gl_Position.w;
}
#elif defined FRAGMENT_SHADER
uniform vec2 u_centre;
uniform float u_radius;
in vec2 v_xz;
in vec4 v_rgba;
out vec4 f_color;
void main() {
    float fade = 1.0 - smoothstep(0.5 * u_radius, u_radius, length(v_xz - u_centre));
    f_color = vec4(v_rgba.rgb, v_rgba.a * fade);
}
#endif
