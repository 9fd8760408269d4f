// Full-screen compositing for the transparent pass (one triangle from gl_VertexID, no
// attributes; each pixel reads its own texel).
// u_premultiply true: a depth-peel layer going under the accumulator (blend ONE_MINUS_DST_ALPHA,
// ONE), output (a·C, a). false: a texture as it is: the accumulator (ΣT·a·C, 1 − T) over the
// frame (blend ONE, ONE_MINUS_SRC_ALPHA), or the sorted mode's float canvas copied back.
#if defined VERTEX_SHADER
out float gl_ClipDistance[3];
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
    for (int i = 0; i < 3; ++i) gl_ClipDistance[i] = 1.0;  // a view's clip plane keeps it all
}
#elif defined FRAGMENT_SHADER
uniform sampler2D u_source;
uniform bool u_premultiply;
out vec4 f_color;
void main() {
    vec4 c = texelFetch(u_source, ivec2(gl_FragCoord.xy), 0);
    f_color = u_premultiply ? vec4(c.rgb * c.a, c.a) : c;
}
#endif
