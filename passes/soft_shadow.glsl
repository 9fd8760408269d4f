#version 450 core
// Soft shadows, the resolve (passes/soft_shadow.py): one triangle over the scissor box; each
// pixel (each sample under MSAA) counts the bits its area light's samples set in the bit
// target and blends the shadow once, C = a_s·f·shadow + (1 − a_s·f)·C, f = count / k.
#if defined VERTEX_SHADER
out float gl_ClipDistance[3];
void main() {
    gl_Position = vec4(float((gl_VertexID & 1) << 2) - 1.0,
                       float((gl_VertexID & 2) << 1) - 1.0, 0.0, 1.0);
    gl_ClipDistance[0] = gl_ClipDistance[1] = gl_ClipDistance[2] = 1.0;  // never clipped
}
#elif defined FRAGMENT_SHADER
#if defined MULTISAMPLE
uniform sampler2DMS u_bits;
#define BITS texelFetch(u_bits, ivec2(gl_FragCoord.xy), gl_SampleID)
#else
uniform sampler2D u_bits;
#define BITS texelFetch(u_bits, ivec2(gl_FragCoord.xy), 0)
#endif
uniform vec4 u_shadow;   // shadow colour (rgb) and a_s / k
out vec4 f_color;
void main() {
    // RGBA16 unorm: each channel holds 16 sample bits exactly (v = bits / 65535)
    ivec4 n = bitCount(uvec4(BITS * 65535.0 + 0.5));
    f_color = vec4(u_shadow.rgb, u_shadow.a * float(n.x + n.y + n.z + n.w));
}
#endif
