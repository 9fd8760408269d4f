// Fog plugin: each opaque item redrawn where it is the visible surface (depth test ==, same
// position computation as passes/lit.glsl, gl_Position invariant), emitting the fog colour with
// alpha = the fog factor of its view depth, so blending gives f·fog + (1 − f)·C.
#if defined VERTEX_SHADER
uniform mat4 u_view_from_local;
uniform mat4 u_clip_from_view;
in vec3 in_position;
out float v_depth;               // view depth: distance along the view axis, scene units
invariant gl_Position;
void main() {
    vec4 p = vec4(in_position, 1.0);
    vec4 pv = u_view_from_local * p;
    v_depth = -pv.z;
    gl_Position = u_clip_from_view * pv;
}
#elif defined FRAGMENT_SHADER
uniform int u_mode;              // 0: exp, 1: linear
uniform float u_density;         // exp: per scene unit
uniform float u_start;           // no fog nearer than this view depth
uniform float u_end;             // linear: full fog from this view depth on
uniform vec3 u_fog;
in float v_depth;
out vec4 f_color;
void main() {
    float d = max(v_depth - u_start, 0.0);
    float f = u_mode == 0 ? 1.0 - exp(-u_density * d) : clamp(d / (u_end - u_start), 0.0, 1.0);
    f_color = vec4(u_fog, f);
}
#endif
