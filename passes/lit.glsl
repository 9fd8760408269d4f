// Shared by every pass that draws scene geometry. Positions are local; the matrices were
// composed in float64 on the CPU (camera-relative), so float32 here loses little.
// Every draw is instanced: one instance per item, its data in per-instance attributes
// (view_from_local, the normal matrix, colour + alpha, three clip planes in local
// coordinates), so items sharing a mesh are one draw and all draws run the very same code.
// TEXTURED (fragment stage) multiplies colour and alpha by the base-colour texture at v_uv
// (an RGBA16F texture of linear values, decoded from sRGB on the CPU: before filtering).
#if defined VERTEX_SHADER
uniform mat4 u_clip_from_view;
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in mat4 i_view_from_local;
in mat3 i_normal_view;           // inverse transpose of i_view_from_local's 3x3
in vec4 i_rgba;                  // colour and alpha (the flat colour of flat draws)
in vec4 i_clip0;                 // clip planes in local coordinates; (0,0,0,1) clips nothing
in vec4 i_clip1;
in vec4 i_clip2;
out vec3 v_pos_view;
out vec3 v_normal_view;
out vec2 v_uv;
flat out vec4 v_rgba;
out float gl_ClipDistance[3];
invariant gl_Position;           // stencil marking redraws must hit the very same depths
void main() {
    vec4 p = vec4(in_position, 1.0);
    vec4 pv = i_view_from_local * p;
    v_pos_view = pv.xyz;
    // renormalised per corner (SPEC), then interpolated and renormalised per fragment
    v_normal_view = normalize(i_normal_view * in_normal);
    v_rgba = i_rgba;
    v_uv = in_uv;
    gl_Position = u_clip_from_view * pv;
    gl_ClipDistance[0] = dot(i_clip0, p);
    gl_ClipDistance[1] = dot(i_clip1, p);
    gl_ClipDistance[2] = dot(i_clip2, p);
}
#elif defined FRAGMENT_SHADER
#if defined VISIBILITY && defined MULTISAMPLE
#extension GL_ARB_sample_shading : require
#endif
// LIGHT_COUNT is defined when the program is compiled (one program per light count): on
// llvmpipe a loop with a constant bound is unrolled and indexes the arrays statically, which
// made a screen-filling lit draw 5.6x cheaper than a loop bounded by a uniform.
#define MAX_LIGHTS 16
uniform float u_ambient;
uniform vec4 u_light_pos[MAX_LIGHTS];   // view space; w = 0 directional (towards the light)
uniform vec3 u_light_rgb[MAX_LIGHTS];   // colour times intensity
#if defined VISIBILITY
#if defined MULTISAMPLE
uniform sampler2DMS u_vis[VISIBILITY];
#define VIS_FETCH(j) texelFetch(u_vis[j], ivec2(gl_FragCoord.xy), gl_SampleID)
#else
uniform sampler2D u_vis[VISIBILITY];
#define VIS_FETCH(j) texelFetch(u_vis[j], ivec2(gl_FragCoord.xy), 0)
#endif
#endif
in vec3 v_pos_view;
in vec3 v_normal_view;
in vec2 v_uv;
flat in vec4 v_rgba;
out vec4 f_color;
#if defined TEXTURED || defined CAST_TEXEL_ALPHA
uniform sampler2D u_texture;
#endif
void main() {
#if defined FLAT_ONLY && defined CAST_TEXEL_ALPHA
    // the physical shadows' cast of a caster whose texels are glass (passes/visibility.py):
    // what it lets through, 1 − alpha · texel alpha in the channels v_rgba holds alpha in
    f_color = vec4(1.0) - v_rgba * texture(u_texture, v_uv).a;
}
#elif defined FLAT_ONLY
    // the flat program (ScenePainter's flat draws): stencil marks, shadows, fills
    f_color = v_rgba;
}
#else
    vec3 n = normalize(v_normal_view);
    if (!gl_FrontFacing) n = -n;
    vec3 light = vec3(u_ambient);
#if defined VISIBILITY
    // a receiver redrawn by the physical shadows: each light's term times its V, read per
    // pixel (per sample under MSAA) from the visibility targets, four lights a texture
    vec3 seen = vec3(u_ambient);
    vec4 vis[4];  // sampler arrays take constant indices only (GLSL 3.30)
    vis[0] = VIS_FETCH(0);
#if VISIBILITY > 1
    vis[1] = VIS_FETCH(1);
#endif
#if VISIBILITY > 2
    vis[2] = VIS_FETCH(2);
#endif
#if VISIBILITY > 3
    vis[3] = VIS_FETCH(3);
#endif
#endif
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        vec4 L = u_light_pos[i];
#if defined PHYSICAL
        // physical light: a point light falls off as 1/d² (d from its centre)
        vec3 to = L.xyz - v_pos_view;
        vec3 l = L.w == 0.0 ? normalize(L.xyz) : normalize(to);
        vec3 term = u_light_rgb[i] * (max(0.0, dot(n, l)) / (L.w == 0.0 ? 1.0 : dot(to, to)));
        light += term;
#if defined VISIBILITY
        seen += term * vis[i / 4][i % 4];
#endif
#else
        vec3 l = L.w == 0.0 ? normalize(L.xyz) : normalize(L.xyz - v_pos_view);
        light += u_light_rgb[i] * max(0.0, dot(n, l));
#endif
    }
#if defined TEXTURED
    vec4 base = v_rgba * texture(u_texture, v_uv);
#else
    vec4 base = v_rgba;
#endif
#if defined VISIBILITY
    f_color = vec4(clamp(base.rgb * seen, 0.0, 1.0), base.a);
#else
    f_color = vec4(clamp(base.rgb * light, 0.0, 1.0), base.a);
#endif
}
#endif
#endif
