/* The CPU culling's kernel (passes/triangles.py says what it decides; passes/cullkernel.py
 * builds and loads this file). Plain C99, no Python API: called through ctypes.
 *
 * planefx_cover: which triangles of k items may produce a fragment, the same answer as
 * triangles._covering (and, with planes, triangles.decide's "back_then_front" split).
 *   rows     (5, 4) float64: window rows less the window's bias times w, times clip_from_world
 *   corners  (4, k * u) float64: each item's u corners, world, homogeneous, item after item
 *   tri      (3, t) int64: each triangle's corner ids (0 .. u - 1)
 *   lo, hi   (4,) float64: the clamps less the bias (first x, y; negated last x, y)
 *   limit    a first and a negated last meet when their sum is at most this
 *   point    (4,) float64 and planes (4, k * t) float64, or both NULL: with them, split by
 *            the sign of point . plane (front: > 0)
 *   out      (k, t) uint8 (no planes), or (k, 2, t): back then front per item
 * Returns the number of triangles kept, or -1 when out of memory (nothing written).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#define MIN2(a, b) ((a) < (b) ? (a) : (b))
#define MIN3(a, b, c) MIN2(MIN2(a, b), c)

int64_t planefx_cover(const double *rows, const double *corners, int64_t k, int64_t u,
                      const int64_t *tri, int64_t t, const double *lo, const double *hi,
                      int64_t limit, const double *point, const double *planes, uint8_t *out)
{
    int64_t n = k * u, kept = 0;
    /* per corner: first x, first y, negated last x, negated last y, behind; row after row */
    int32_t *ends = malloc(sizeof(int32_t) * 5 * (size_t)(n > 0 ? n : 1));
    if (ends == NULL)
        return -1;
    const double *restrict x = corners, *restrict y = corners + n, *restrict z = corners + 2 * n,
                 *restrict h = corners + 3 * n;
    int32_t *restrict e0 = ends, *restrict e1 = ends + n, *restrict e2 = ends + 2 * n,
            *restrict e3 = ends + 3 * n, *restrict behind = ends + 4 * n;
    const double r[20] = {rows[0], rows[1], rows[2], rows[3], rows[4], rows[5], rows[6],
                          rows[7], rows[8], rows[9], rows[10], rows[11], rows[12], rows[13],
                          rows[14], rows[15], rows[16], rows[17], rows[18], rows[19]};
    const double l0 = lo[0], l1 = lo[1], l2 = lo[2], l3 = lo[3];
    const double h0 = hi[0], h1 = hi[1], h2 = hi[2], h3 = hi[3];
    for (int64_t c = 0; c < n; c++) {
        double w = r[16] * x[c] + r[17] * y[c] + r[18] * z[c] + r[19] * h[c];
        behind[c] = w <= 0.0;  /* at or behind the eye plane: always kept */
        w = w <= 0.0 ? 1.0 : w;
        /* each clamped as fmin(fmax(v, lo), hi): a NaN takes lo */
        double v0 = (r[0] * x[c] + r[1] * y[c] + r[2] * z[c] + r[3] * h[c]) / w;
        double v1 = (r[4] * x[c] + r[5] * y[c] + r[6] * z[c] + r[7] * h[c]) / w;
        double v2 = (r[8] * x[c] + r[9] * y[c] + r[10] * z[c] + r[11] * h[c]) / w;
        double v3 = (r[12] * x[c] + r[13] * y[c] + r[14] * z[c] + r[15] * h[c]) / w;
        v0 = v0 >= l0 ? v0 : l0;
        v1 = v1 >= l1 ? v1 : l1;
        v2 = v2 >= l2 ? v2 : l2;
        v3 = v3 >= l3 ? v3 : l3;
        e0[c] = (int32_t)(v0 > h0 ? h0 : v0);
        e1[c] = (int32_t)(v1 > h1 ? h1 : v1);
        e2[c] = (int32_t)(v2 > h2 ? h2 : v2);
        e3[c] = (int32_t)(v3 > h3 ? h3 : v3);
    }
    const int64_t *t0 = tri, *t1 = tri + t, *t2 = tri + 2 * t;
    for (int64_t i = 0; i < k; i++) {
        const double *pl = planes ? planes + i * t : NULL;
        uint8_t *o = out + (planes ? 2 : 1) * i * t;
        for (int64_t j = 0; j < t; j++) {
            int64_t a = i * u + t0[j], b = i * u + t1[j], c = i * u + t2[j];
            int32_t s0 = MIN3(e0[a], e0[b], e0[c]) + MIN3(e2[a], e2[b], e2[c]);
            int32_t s1 = MIN3(e1[a], e1[b], e1[c]) + MIN3(e3[a], e3[b], e3[c]);
            uint8_t keep = ((s0 > s1 ? s0 : s1) <= limit) | behind[a] | behind[b] | behind[c];
            if (pl == NULL) {
                o[j] = keep;
            } else {
                double f = point[0] * pl[j] + point[1] * pl[j + k * t]
                           + point[2] * pl[j + 2 * k * t] + point[3] * pl[j + 3 * k * t];
                uint8_t front = f > 0.0;
                o[j] = keep && !front;
                o[t + j] = keep && front;
            }
            kept += keep;
        }
    }
    free(ends);
    return kept;
}

/* planefx_draws: a culled group's multi-draw from its keep mask, as
 * drawbuffers.DrawBuffers._culled makes it.
 *   keep     (count * sides, t) uint8: per item (and side), the triangles drawn
 *   at       indices of earlier groups in the buffer; base: the group's first vertex;
 *   start    its first instance row
 *   cmd      (count * sides, 5) uint32 out: count, 1, first index, base vertex, instance row
 *   idx      (3 * kept) uint32 out: each kept triangle's three corners, draw after draw
 * Returns the number of indices written times 2^32 plus the number of commands (draws with
 * no triangle get none).
 */
int64_t planefx_draws(const uint8_t *keep, int64_t count, int64_t sides, int64_t t, int64_t at,
                      int64_t base, int64_t start, uint32_t *cmd, uint32_t *idx)
{
    int64_t n = 0, first = at;
    uint32_t *o = idx;
    for (int64_t d = 0; d < count * sides; d++) {
        const uint8_t *m = keep + d * t;
        uint32_t *begin = o;
        for (int64_t j = 0; j < t; j++) {
            if (m[j]) {
                o[0] = (uint32_t)(3 * j);
                o[1] = (uint32_t)(3 * j + 1);
                o[2] = (uint32_t)(3 * j + 2);
                o += 3;
            }
        }
        if (o != begin) {
            uint32_t *c = cmd + 5 * n++;
            c[0] = (uint32_t)(o - begin);
            c[1] = 1;
            c[2] = (uint32_t)first;
            c[3] = (uint32_t)base;
            c[4] = (uint32_t)(start + d / sides);
            first += o - begin;
        }
    }
    return (int64_t)(o - idx) << 32 | n;
}
