// Physical shadows, the fast path (passes/shadow_removal.py): lit.glsl's flat program (its
// main renamed lit_main by the pass, so the vertex stage is the very same code) with a fragment
// stage that outputs, at the point p on the receiver plane a projected caster covers,
// (a·T(p), a): a the caster's alpha (1 opaque), T(p) = u_removal_rgb · max(0, n·l) / d² (1 for
// a directional light) the receiver's linear term of the light, worked out as lit.glsl's
// PHYSICAL shading works it out. The blend removes a·T·V from the colour and leaves V·(1 − a)
// in alpha.
// A caster vertex through the shadow matrix is homogeneous: its point on the plane is
// v_pos_view / v_w (both interpolated perspective-correct, so the quotient is the point the
// fragment covers).
#undef main
#if defined VERTEX_SHADER
out float v_w;
void main() {
    lit_main();
    v_w = (i_view_from_local * vec4(in_position, 1.0)).w;
}
#elif defined FRAGMENT_SHADER
in float v_w;
uniform vec4 u_removal_light;   // view space; w = 0 directional (towards the light)
uniform vec3 u_removal_rgb;     // receiver colour · light colour · intensity (· mirror alpha)
uniform vec3 u_removal_normal;  // the receiver's normal, view space (its front side)
void main() {
    vec4 L = u_removal_light;
    vec3 to = L.xyz - v_pos_view / v_w;
    vec3 l = L.w == 0.0 ? normalize(L.xyz) : normalize(to);
    vec3 term = u_removal_rgb * (max(0.0, dot(u_removal_normal, l))
                                 / (L.w == 0.0 ? 1.0 : dot(to, to)));
    f_color = vec4(v_rgba.a * term, v_rgba.a);
}
#endif
