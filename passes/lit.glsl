// Shared by every pass that draws scene geometry. Positions are local; the matrices were
// composed in float64 on the CPU (camera-relative), so float32 here loses little.
#if defined VERTEX_SHADER
uniform mat4 u_view_from_local;
uniform mat4 u_clip_from_view;
uniform mat3 u_normal_view;      // inverse transpose of u_view_from_local's 3x3
uniform vec4 u_clip_local[3];    // planes in local coordinates; (0,0,0,1) clips nothing
in vec3 in_position;
in vec3 in_normal;
out vec3 v_pos_view;
out vec3 v_normal_view;
out float gl_ClipDistance[3];
invariant gl_Position;           // stencil marking redraws must hit the very same depths
void main() {
    vec4 p = vec4(in_position, 1.0);
    vec4 pv = u_view_from_local * p;
    v_pos_view = pv.xyz;
    v_normal_view = u_normal_view * in_normal;
    gl_Position = u_clip_from_view * pv;
    for (int i = 0; i < 3; ++i) gl_ClipDistance[i] = dot(u_clip_local[i], p);
}
#elif defined FRAGMENT_SHADER
#define MAX_LIGHTS 16
uniform int u_mode;              // 0: SPEC shading, 1: the flat colour u_flat
uniform vec4 u_flat;
uniform vec3 u_color;
uniform float u_alpha;
uniform float u_ambient;
uniform int u_light_count;
uniform vec4 u_light_pos[MAX_LIGHTS];   // view space; w = 0 directional (towards the light)
uniform vec3 u_light_rgb[MAX_LIGHTS];   // colour times intensity
in vec3 v_pos_view;
in vec3 v_normal_view;
out vec4 f_color;
void main() {
#if defined FLAT_ONLY
    // the flat program (ScenePainter's flat draws): llvmpipe runs both sides of a uniform
    // branch under a mask, so a flat draw through the lit code pays for the lighting loop
    f_color = u_flat;
}
#else
    if (u_mode == 1) { f_color = u_flat; return; }
    vec3 n = normalize(v_normal_view);
    if (!gl_FrontFacing) n = -n;
    vec3 light = vec3(u_ambient);
    for (int i = 0; i < u_light_count; ++i) {
        vec4 L = u_light_pos[i];
        vec3 l = L.w == 0.0 ? normalize(L.xyz) : normalize(L.xyz - v_pos_view);
        light += u_light_rgb[i] * max(0.0, dot(n, l));
    }
    f_color = vec4(clamp(u_color * light, 0.0, 1.0), u_alpha);
}
#endif
#endif
