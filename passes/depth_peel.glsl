// Depth peeling, one layer per draw: lit.glsl (its main renamed lit_main by the pass, so the
// shading is exactly SPEC §1) behind a fragment test that keeps only surfaces strictly in front
// of the opaque depth and strictly behind the previous layer. The peel depth buffer is
// DEPTH_COMPONENT32F, so a layer's stored depth is its gl_FragCoord.z bit for bit and the
// "strictly behind" test never peels the same surface twice.
#undef main
#if defined VERTEX_SHADER
void main() { lit_main(); }
#elif defined FRAGMENT_SHADER
uniform sampler2D u_opaque_depth;   // window depth of the opaque scene (0 near .. 1 far)
uniform sampler2D u_peeled_depth;   // window depth of the previous layer
uniform bool u_first_layer;
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    float z = gl_FragCoord.z;
    if (z >= texelFetch(u_opaque_depth, px, 0).r) discard;
    if (!u_first_layer && z <= texelFetch(u_peeled_depth, px, 0).r) discard;
    lit_main();
}
#endif
