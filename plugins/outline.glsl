// Outline plugin: the object drawn once per integer pixel offset (dx, dy) with
// dx² + dy² <= r², one instance each, so the union of the copies is the object's silhouette
// dilated by a disc of radius r pixels. The position is computed as in passes/lit.glsl.
#if defined VERTEX_SHADER
uniform mat4 u_view_from_local;
uniform mat4 u_clip_from_view;
uniform vec2 u_ndc_per_px;       // (2 / width, 2 / height)
uniform int u_radius;            // pixels
in vec3 in_position;
void main() {
    int side = 2 * u_radius + 1;
    int dx = gl_InstanceID % side - u_radius;
    int dy = gl_InstanceID / side - u_radius;
    vec4 p = u_clip_from_view * (u_view_from_local * vec4(in_position, 1.0));
    if (dx * dx + dy * dy > u_radius * u_radius || (dx == 0 && dy == 0)) {
        gl_Position = vec4(2.0, 2.0, 0.0, 1.0);  // offset outside the disc: clipped away
    } else {
        gl_Position = p + vec4(vec2(dx, dy) * u_ndc_per_px * p.w, 0.0, 0.0);
    }
}
#elif defined FRAGMENT_SHADER
uniform vec4 u_color;
out vec4 f_color;
void main() { f_color = u_color; }
#endif
