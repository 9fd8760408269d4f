// Tone-map plugin, fragment stage only (planefx's FullScreen supplies the vertex stage and
// v_uv). Each pixel reads its own texel of the frame's colour copy and writes, in linear RGB:
// x = exposure · C, extended Reinhard y = x · (1 + x / Lw²) / (1 + x) with Lw = exposure · white,
// times the vignette k = 1 − vignette · r² (r: distance from the centre, 1 in the corners),
// clamped to [0, 1]. Alpha passes through.
uniform sampler2D u_color;       // the frame's colour (texture unit COLOR_UNIT)
uniform float u_exposure;        // factor
uniform float u_white;           // frame value mapped to 1
uniform float u_vignette;        // darkening in the corners, 0..1
uniform vec2 u_aspect;           // (w, h) / max(w, h): r is measured in pixels, not in uv
in vec2 v_uv;
out vec4 f_color;
void main() {
    vec4 c = texelFetch(u_color, ivec2(gl_FragCoord.xy), 0);
    vec3 x = u_exposure * c.rgb;
    float lw = u_exposure * u_white;
    vec3 y = x * (1.0 + x / (lw * lw)) / (1.0 + x);
    vec2 d = (v_uv - 0.5) * u_aspect;
    float r2 = dot(d, d) / dot(0.5 * u_aspect, 0.5 * u_aspect);
    f_color = vec4(clamp(y * (1.0 - u_vignette * r2), 0.0, 1.0), c.a);
}
