// Physical shadows (passes/visibility.py), a full-screen fragment stage drawn over a light's
// box: up to four samples of an area light (one a channel of the scratch target) added into
// that light's visibility channel, V += Σ V_sample / k (where the receiver is marked; per
// sample under MSAA, MULTISAMPLE defined).
#if defined MULTISAMPLE
uniform sampler2DMS u_scratch;
#define SCRATCH texelFetch(u_scratch, ivec2(gl_FragCoord.xy), gl_SampleID)
#else
uniform sampler2D u_scratch;
#define SCRATCH texelFetch(u_scratch, ivec2(gl_FragCoord.xy), 0)
#endif
uniform float u_weight;  // 1 / k
uniform vec4 u_use;      // 1 for the channels holding a sample, else 0
out vec4 f_color;
void main() {
    f_color = vec4(dot(SCRATCH, u_use) * u_weight);
}
