// Shared by every pass that draws scene geometry. Positions are local; the matrices were
// composed in float64 on the CPU (camera-relative), so float32 here loses little.
#if defined VERTEX_SHADER
uniform mat4 u_clip_from_view;
#if defined BATCHED
// Many items in one draw: in_item picks the item's row of u_items, 9 RGBA32F texels holding
// view_from_local (4 columns), its normal matrix (3 columns), colour + alpha, clip plane 0.
uniform sampler2D u_items;
in float in_item;
flat out vec4 v_rgba;
#else
uniform mat4 u_view_from_local;
uniform mat3 u_normal_view;      // inverse transpose of u_view_from_local's 3x3
uniform vec4 u_clip_local[3];    // planes in local coordinates; (0,0,0,1) clips nothing
#endif
in vec3 in_position;
in vec3 in_normal;
out vec3 v_pos_view;
out vec3 v_normal_view;
out float gl_ClipDistance[3];
invariant gl_Position;           // stencil marking redraws must hit the very same depths
void main() {
    vec4 p = vec4(in_position, 1.0);
#if defined BATCHED
    int row = int(in_item);
    mat4 view_from_local = mat4(texelFetch(u_items, ivec2(0, row), 0),
                                texelFetch(u_items, ivec2(1, row), 0),
                                texelFetch(u_items, ivec2(2, row), 0),
                                texelFetch(u_items, ivec2(3, row), 0));
    mat3 normal_view = mat3(texelFetch(u_items, ivec2(4, row), 0).xyz,
                            texelFetch(u_items, ivec2(5, row), 0).xyz,
                            texelFetch(u_items, ivec2(6, row), 0).xyz);
    v_rgba = texelFetch(u_items, ivec2(7, row), 0);
    vec4 clip_local[3] = vec4[3](texelFetch(u_items, ivec2(8, row), 0),
                                 vec4(0.0, 0.0, 0.0, 1.0), vec4(0.0, 0.0, 0.0, 1.0));
#else
    mat4 view_from_local = u_view_from_local;
    mat3 normal_view = u_normal_view;
    vec4 clip_local[3] = u_clip_local;
#endif
    vec4 pv = view_from_local * p;
    v_pos_view = pv.xyz;
    // renormalised per corner (SPEC), then interpolated and renormalised per fragment
    v_normal_view = normalize(normal_view * in_normal);
    gl_Position = u_clip_from_view * pv;
    for (int i = 0; i < 3; ++i) gl_ClipDistance[i] = dot(clip_local[i], p);
}
#elif defined FRAGMENT_SHADER
// LIGHT_COUNT is defined when the program is compiled (one program per light count): on
// llvmpipe a loop with a constant bound is unrolled and indexes the arrays statically, which
// made a screen-filling lit draw 5.6x cheaper than a loop bounded by a uniform.
#define MAX_LIGHTS 16
uniform vec4 u_flat;
#if defined BATCHED
flat in vec4 v_rgba;
#define COLOR v_rgba.rgb
#define ALPHA v_rgba.a
#else
uniform vec3 u_color;
uniform float u_alpha;
#define COLOR u_color
#define ALPHA u_alpha
#endif
uniform float u_ambient;
uniform vec4 u_light_pos[MAX_LIGHTS];   // view space; w = 0 directional (towards the light)
uniform vec3 u_light_rgb[MAX_LIGHTS];   // colour times intensity
in vec3 v_pos_view;
in vec3 v_normal_view;
out vec4 f_color;
void main() {
#if defined FLAT_ONLY
    // the flat program (ScenePainter's flat draws): stencil marks, shadows, fills
    f_color = u_flat;
}
#else
    vec3 n = normalize(v_normal_view);
    if (!gl_FrontFacing) n = -n;
    vec3 light = vec3(u_ambient);
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec4 L = u_light_pos[i];
        vec3 l = L.w == 0.0 ? normalize(L.xyz) : normalize(L.xyz - v_pos_view);
        light += u_light_rgb[i] * max(0.0, dot(n, l));
    }
    f_color = vec4(clamp(COLOR * light, 0.0, 1.0), ALPHA);
}
#endif
#endif
