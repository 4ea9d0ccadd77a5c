/* The fast core's edge test over states in SIMD lanes (issue 24, item 1): C, built by `make`
 * (python -m robots.fast_lanes), called from the numba kernel robots/fast_lanes.py.
 *
 * LANES states of an edge go through each step together, structure of arrays: every per-state
 * quantity (an anchor's rotation, a geometry's pose and box, a body's box) is a row of LANES
 * doubles, and every loop that computes one runs over the lanes innermost; `restrict` tells
 * the compiler the rows do not overlap, so each such loop is two AVX instructions (numba's
 * loops over 8 lanes stayed scalar: its arrays may alias, and the run-time checks for that
 * cost more than the 8 iterations; robots/fast_lanes.py says what was measured), and
 * `#pragma omp simd` (-fopenmp-simd) makes the compiler vectorise the lane loops rather than
 * the short loops around them.
 *
 * This file computes the poses and the broad phase; the exact primitive tests stay in
 * robots/fast_kernel.py (numba), for the (pair, lane) candidates written here. The arithmetic
 * is robots/fast_edge.py's, in the same order and without fused multiply-adds
 * (-ffp-contract=off): the same poses bit for bit, but for the joints' cos and sin, which come
 * from a polynomial within 2e-16 of libm's (libm's are calls, one lane at a time). Boxes are
 * grown by BOX_SLACK so that a difference in the last bit can only add a candidate.
 */
#include <math.h>
#include <stdint.h>

#define LANES 8
#define BOX_SLACK 1e-9
#define GEOM_COLS 18 /* a geometry's row in G: rotation 0-8, centre 9-11, sizes 12-14, radius, margin, kind */
#define G_P 9
#define G_SIZE 12
#define G_KIND 17
#define L_COLS 18 /* a geometry's lane rows: rotation 0-8, centre 9-11, box low 12-14, high 15-17 */
#define L_LO 12
#define SPHERE 0
#define CAPSULE 1
#define BOX 2
#define CYL 3
#define REVOLUTE 0
/* each loop over the lanes is one vector loop (-fopenmp-simd): not the loops around it */
#define SIMD _Pragma("omp simd")
/* min and max as compares (one instruction a lane; fmin and fmax are libm calls where NaN rules apply) */
#define MIN(a, b) ((a) < (b) ? (a) : (b))
#define MAX(a, b) ((a) > (b) ? (a) : (b))

typedef double lane_t[LANES];

/* cos and sin of every lane of x: x = k pi / 2 + r, |r| <= pi / 4 (pi / 2 in two parts: k HI
 * exact for |k| < 2^26); Taylor's series to r^16 there (the next term is below 5e-17); the
 * quadrant q = k mod 4 swaps and signs them. Branch-free (blends), so the loop vectorises. */
static inline void cos_sin_lanes(const double *restrict x, double *restrict c, double *restrict s, int64_t n) {
    for (int64_t l = 0; l < n; l++) {
        const double k = floor(x[l] * 0.6366197723675814 + 0.5);
        const double r = (x[l] - k * 1.570796325802803) - k * 9.920935796805404e-10;
        const double z = r * r;
        const double sr = r + r * z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800
                            + z * (1.0 / 6227020800 + z * (-1.0 / 1307674368000)))))));
        const double cr = 1.0 + z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800
                            + z * (1.0 / 479001600 + z * (-1.0 / 87178291200 + z * (1.0 / 20922789888000))))))));
        const double q = k - 4.0 * floor(k * 0.25);   /* 0, 1, 2, 3 */
        const double odd = q - 2.0 * floor(q * 0.5);   /* 1 in quadrants 1 and 3 */
        const double cc = odd != 0.0 ? sr : cr, ss = odd != 0.0 ? cr : sr;
        c[l] = ((q > 0.5) & (q < 2.5)) ? -cc : cc;  /* quadrants 1, 2 */
        s[l] = q > 1.5 ? -ss : ss;                  /* quadrants 2, 3 */
    }
}

/* cos and sin for the tests (tests/test_fast_lanes.py compares them with libm's). */
void bm_cos_sin(const double *x, double *c, double *s, int64_t n) { cos_sin_lanes(x, c, s, n); }

static inline int axis_index(const double *a) {
    if (a[1] == 0.0 && a[2] == 0.0) return 0;
    if (a[0] == 0.0 && a[2] == 0.0) return 1;
    if (a[0] == 0.0 && a[1] == 0.0) return 2;
    return -1;
}

/* Every anchor's world pose in every lane (LA: na x 12 rows of LANES: rotation, position),
 * parents first, as fast_edge.edge_free computes it state by state; Q: the lanes' values of
 * the plan's columns (column-major: Q[i * LANES + lane]). */
static void anchors(const double *restrict Q, int64_t na,
                    const int64_t *restrict anc_joint, const int64_t *restrict anc_col, const int64_t *restrict anc_par,
                    const int64_t *restrict jtype, const double *restrict jaxis, const double *restrict preR,
                    const double *restrict prep, lane_t *restrict LA) {
    lane_t b[12], v, c, s, rot[9];
    for (int64_t k = 0; k < na; k++) {
        const int64_t j = anc_joint[k], A = anc_par[k], i = anc_col[k];
        const double *pR = preR + 9 * k, *pp = prep + 3 * k, *ax = jaxis + 3 * j;
        lane_t *restrict out = LA + 12 * k;
        SIMD for (int l = 0; l < LANES; l++) v[l] = Q[i * LANES + l];
        if (A < 0) {
            for (int e = 0; e < 9; e++)
                SIMD for (int l = 0; l < LANES; l++) b[e][l] = pR[e];
            for (int r = 0; r < 3; r++)
                SIMD for (int l = 0; l < LANES; l++) b[9 + r][l] = pp[r];
        } else {
            const lane_t *P = LA + 12 * A;
            for (int r = 0; r < 3; r++) {
                for (int cc = 0; cc < 3; cc++) {
                    const double p0 = pR[cc], p1 = pR[3 + cc], p2 = pR[6 + cc];
                    SIMD for (int l = 0; l < LANES; l++) b[3 * r + cc][l] = P[3 * r][l] * p0 + P[3 * r + 1][l] * p1 + P[3 * r + 2][l] * p2;
                }
                const double p0 = pp[0], p1 = pp[1], p2 = pp[2];
                SIMD for (int l = 0; l < LANES; l++) b[9 + r][l] = P[9 + r][l] + P[3 * r][l] * p0 + P[3 * r + 1][l] * p1 + P[3 * r + 2][l] * p2;
            }
        }
        const double x = ax[0], y = ax[1], zz = ax[2];
        if (jtype[j] == REVOLUTE) {
            cos_sin_lanes(v, c, s, LANES);
            const int ai = axis_index(ax);
            if (ai >= 0) { /* about +-e_i: the rotation's zero entries left out (the same sums, bit for bit) */
                const int aj = (ai + 1) % 3, ak = (ai + 2) % 3;
                const double sg = ax[ai];
                for (int r = 0; r < 3; r++) {
                    SIMD for (int l = 0; l < LANES; l++) {
                        const double bj = b[3 * r + aj][l], bk = b[3 * r + ak][l];
                        out[3 * r + aj][l] = bj * c[l] + bk * (sg * s[l]);
                        out[3 * r + ak][l] = bj * (0.0 - sg * s[l]) + bk * c[l];
                        out[3 * r + ai][l] = b[3 * r + ai][l] * (c[l] + sg * sg * (1.0 - c[l]));
                    }
                    SIMD for (int l = 0; l < LANES; l++) out[9 + r][l] = b[9 + r][l];
                }
            } else { /* dls_kernel._rotation, lane by lane */
                SIMD for (int l = 0; l < LANES; l++) {
                    const double C = 1.0 - c[l], cl = c[l], sl = s[l];
                    rot[0][l] = cl + x * x * C;
                    rot[1][l] = x * y * C - zz * sl;
                    rot[2][l] = x * zz * C + y * sl;
                    rot[3][l] = y * x * C + zz * sl;
                    rot[4][l] = cl + y * y * C;
                    rot[5][l] = y * zz * C - x * sl;
                    rot[6][l] = zz * x * C - y * sl;
                    rot[7][l] = zz * y * C + x * sl;
                    rot[8][l] = cl + zz * zz * C;
                }
                for (int r = 0; r < 3; r++) {
                    for (int cc = 0; cc < 3; cc++)
                        SIMD for (int l = 0; l < LANES; l++)
                            out[3 * r + cc][l] = b[3 * r][l] * rot[cc][l] + b[3 * r + 1][l] * rot[3 + cc][l] + b[3 * r + 2][l] * rot[6 + cc][l];
                    SIMD for (int l = 0; l < LANES; l++) out[9 + r][l] = b[9 + r][l];
                }
            }
        } else { /* prismatic */
            for (int r = 0; r < 3; r++) {
                for (int cc = 0; cc < 3; cc++)
                    SIMD for (int l = 0; l < LANES; l++) out[3 * r + cc][l] = b[3 * r + cc][l];
                SIMD for (int l = 0; l < LANES; l++)
                    out[9 + r][l] = b[9 + r][l] + v[l] * (b[3 * r][l] * x + b[3 * r + 1][l] * y + b[3 * r + 2][l] * zz);
            }
        }
    }
}

/* Every grouped geometry's pose and box in every lane (L), each body's box (LB: the union). */
static void geometries(int64_t na, const int64_t *restrict grp_start, const int64_t *restrict grp_items,
                       const double *restrict G, const double *restrict relR, const double *restrict relp,
                       const lane_t *restrict LA, lane_t *restrict L, lane_t *restrict LB) {
    for (int64_t k = 0; k < na; k++) {
        const lane_t *A = LA + 12 * k;
        lane_t *restrict B = LB + 6 * k;
        for (int a = 0; a < 3; a++)
            SIMD for (int l = 0; l < LANES; l++) {
                B[a][l] = INFINITY;
                B[3 + a][l] = -INFINITY;
            }
        for (int64_t x = grp_start[k]; x < grp_start[k + 1]; x++) {
            const int64_t g = grp_items[x];
            const double *rR = relR + 9 * g, *rp = relp + 3 * g, *row = G + GEOM_COLS * g;
            lane_t *restrict out = L + L_COLS * x;
            const int kind = (int)row[G_KIND];
            /* a capsule's tests read its axis (the rotation's last column) alone, a sphere's none */
            const int c0 = kind >= BOX ? 0 : (kind == CAPSULE ? 2 : 3);
            for (int r = 0; r < 3; r++) {
                for (int c = c0; c < 3; c++) {
                    const double p0 = rR[c], p1 = rR[3 + c], p2 = rR[6 + c];
                    SIMD for (int l = 0; l < LANES; l++) out[3 * r + c][l] = A[3 * r][l] * p0 + A[3 * r + 1][l] * p1 + A[3 * r + 2][l] * p2;
                }
                const double p0 = rp[0], p1 = rp[1], p2 = rp[2];
                SIMD for (int l = 0; l < LANES; l++) out[G_P + r][l] = A[9 + r][l] + A[3 * r][l] * p0 + A[3 * r + 1][l] * p1 + A[3 * r + 2][l] * p2;
            }
            /* the half extent e along each world axis, fast_kernel.aabb's cases, one loop each */
            const double s0 = row[G_SIZE], s1 = row[G_SIZE + 1], s2 = row[G_SIZE + 2];
            double e[3][LANES];
            for (int a = 0; a < 3; a++) {
                const double *R0 = out[3 * a], *R1 = out[3 * a + 1], *R2 = out[3 * a + 2];
                if (kind == SPHERE)
                    SIMD for (int l = 0; l < LANES; l++) e[a][l] = s0 + BOX_SLACK;
                else if (kind == CAPSULE)
                    SIMD for (int l = 0; l < LANES; l++) e[a][l] = s0 + fabs(R2[l]) * s1 + BOX_SLACK;
                else if (kind == BOX)
                    SIMD for (int l = 0; l < LANES; l++) e[a][l] = fabs(R0[l]) * s0 + fabs(R1[l]) * s1 + fabs(R2[l]) * s2 + BOX_SLACK;
                else
                    SIMD for (int l = 0; l < LANES; l++)
                        e[a][l] = fabs(R2[l]) * s2 + sqrt(MAX(1.0 - R2[l] * R2[l], 0.0)) * s0 * 1.4142135623730951 + BOX_SLACK;
                SIMD for (int l = 0; l < LANES; l++) {
                    const double lo = out[G_P + a][l] - e[a][l], hi = out[G_P + a][l] + e[a][l];
                    out[L_LO + a][l] = lo;
                    out[L_LO + 3 + a][l] = hi;
                    B[a][l] = MIN(B[a][l], lo);
                    B[3 + a][l] = MAX(B[3 + a][l], hi);
                }
            }
        }
    }
}

/* mask[l] &= lane box a (rows at Xa + lo_at) overlaps lane box b; any lane left. */
static inline int64_t lanes_overlap(const lane_t *restrict a, const lane_t *restrict b, int64_t *restrict mask) {
    int64_t any = 0;
    SIMD for (int l = 0; l < LANES; l++) {
        const int64_t m = mask[l] & (a[3][l] >= b[0][l]) & (b[3][l] >= a[0][l]) & (a[4][l] >= b[1][l]) & (b[4][l] >= a[1][l])
                          & (a[5][l] >= b[2][l]) & (b[5][l] >= a[2][l]);
        mask[l] = m;
        any |= m;
    }
    return any;
}

/* mask[l] &= lane box a overlaps the static box (lo, hi); any lane left. */
static inline int64_t static_overlap(const lane_t *restrict a, const double *restrict lo, const double *restrict hi, int64_t *restrict mask) {
    int64_t any = 0;
    SIMD for (int l = 0; l < LANES; l++) {
        const int64_t m = mask[l] & (a[3][l] >= lo[0]) & (hi[0] >= a[0][l]) & (a[4][l] >= lo[1]) & (hi[1] >= a[1][l])
                          & (a[5][l] >= lo[2]) & (hi[2] >= a[2][l]);
        mask[l] = m;
        any |= m;
    }
    return any;
}

typedef struct {
    int64_t *out; /* (e, h, lane mask) triples */
    int64_t n, cap;
} cands_t;

static inline int emit(cands_t *cd, int64_t e, int64_t h, const int64_t *mask) {
    if (cd->n >= cd->cap) return 0;
    int64_t bits = 0;
    SIMD for (int l = 0; l < LANES; l++) bits |= (int64_t)(mask[l] != 0) << l;
    cd->out[3 * cd->n] = e;
    cd->out[3 * cd->n + 1] = h;
    cd->out[3 * cd->n + 2] = bits;
    cd->n++;
    return 1;
}

/* The batch of LANES states Q (the plan's columns, column-major): poses into L, LB (LT, the trees'
 * boxes), then the broad phase -- bodies against bodies, the trees against the large static
 * bodies, each body against the small ones in the grid cells its boxes cover -- writing each
 * pair of geometries whose boxes overlap in some lane, with those lanes as bits, to cand.
 * Returns the number of candidates, or -1 when more than cap were found (the caller checks
 * the batch state by state). */
int64_t bm_lanes_batch(const double *Q, int64_t na, const int64_t *anc_joint,
                       const int64_t *anc_col, const int64_t *anc_par, const int64_t *jtype, const double *jaxis,
                       const double *preR, const double *prep, const int64_t *grp_start, const int64_t *grp_items,
                       const double *G, const double *relR, const double *relp, double *L_, double *LB_, double *LT_,
                       double *LA_, int64_t nt, const int64_t *tree_start, const int64_t *tree_items, int64_t ngp,
                       const int64_t *gpairs, const int64_t *gp_start, const int64_t *gp_items, const int64_t *slot,
                       const double *lo, const double *hi, const int64_t *cells, const int64_t *items, int64_t nitems,
                       const double *grid, int64_t *stamp, int64_t *token, const uint8_t *active, int64_t m,
                       int64_t *cand, int64_t cap) {
    lane_t *L = (lane_t *)L_, *LB = (lane_t *)LB_, *LT = (lane_t *)LT_, *LA = (lane_t *)LA_;
    anchors(Q, na, anc_joint, anc_col, anc_par, jtype, jaxis, preR, prep, LA);
    geometries(na, grp_start, grp_items, G, relR, relp, LA, L, LB);
    for (int64_t t = 0; t < nt; t++) {
        lane_t *T = LT + 6 * t;
        for (int a = 0; a < 3; a++)
            SIMD for (int l = 0; l < LANES; l++) {
                T[a][l] = INFINITY;
                T[3 + a][l] = -INFINITY;
            }
        for (int64_t x = tree_start[t]; x < tree_start[t + 1]; x++) {
            const lane_t *B = LB + 6 * tree_items[x];
            for (int a = 0; a < 3; a++)
                SIMD for (int l = 0; l < LANES; l++) {
                    T[a][l] = MIN(T[a][l], B[a][l]);
                    T[3 + a][l] = MAX(T[3 + a][l], B[3 + a][l]);
                }
        }
    }
    cands_t cd = {cand, 0, cap};
    int64_t M[LANES], M2[LANES], M3[LANES];
    for (int64_t x = 0; x < ngp; x++) {
        SIMD for (int l = 0; l < LANES; l++) M[l] = 1;
        if (!lanes_overlap(LB + 6 * gpairs[2 * x], LB + 6 * gpairs[2 * x + 1], M)) continue;
        for (int64_t y = gp_start[x]; y < gp_start[x + 1]; y++) {
            const int64_t e = gp_items[2 * y], h = gp_items[2 * y + 1];
            SIMD for (int l = 0; l < LANES; l++) M2[l] = M[l];
            if (lanes_overlap(L + L_COLS * slot[e] + L_LO, L + L_COLS * slot[h] + L_LO, M2) && !emit(&cd, e, h, M2)) return -1;
        }
    }
    for (int64_t t = 0; t < nt; t++) {
        for (int64_t x = 0; x < cells[0]; x++) {
            const int64_t s = items[x];
            SIMD for (int l = 0; l < LANES; l++) M[l] = 1;
            if (!static_overlap(LT + 6 * t, lo + 3 * s, hi + 3 * s, M)) continue;
            for (int64_t y = tree_start[t]; y < tree_start[t + 1]; y++) {
                const int64_t k = tree_items[y];
                SIMD for (int l = 0; l < LANES; l++) M2[l] = M[l];
                if (!static_overlap(LB + 6 * k, lo + 3 * s, hi + 3 * s, M2)) continue;
                for (int64_t z = grp_start[k]; z < grp_start[k + 1]; z++) {
                    const int64_t g = grp_items[z];
                    if (!active[g * m + s]) continue;
                    SIMD for (int l = 0; l < LANES; l++) M3[l] = M2[l];
                    if (static_overlap(L + L_COLS * z + L_LO, lo + 3 * s, hi + 3 * s, M3) && !emit(&cd, g, s, M3)) return -1;
                }
            }
        }
    }
    if (nitems > cells[0]) { /* the small static bodies in the grid: per body, the cells its boxes cover */
        const double x0 = grid[0], y0 = grid[1], cell = grid[2];
        const int64_t nx = (int64_t)grid[3], ny = (int64_t)grid[4];
        for (int64_t k = 0; k < na; k++) {
            if (grp_start[k] == grp_start[k + 1]) continue;
            const lane_t *B = LB + 6 * k;
            double bl0 = B[0][0], bl1 = B[1][0], bh0 = B[3][0], bh1 = B[4][0];
            for (int l = 1; l < LANES; l++) {
                bl0 = MIN(bl0, B[0][l]);
                bl1 = MIN(bl1, B[1][l]);
                bh0 = MAX(bh0, B[3][l]);
                bh1 = MAX(bh1, B[4][l]);
            }
            /* fast_kernel.grid_cells: int() truncates towards zero, as here */
            int64_t i0 = (int64_t)((bl0 - x0) / cell), i1 = (int64_t)((bh0 - x0) / cell);
            int64_t j0 = (int64_t)((bl1 - y0) / cell), j1 = (int64_t)((bh1 - y0) / cell);
            i0 = i0 > 0 ? i0 : 0;
            j0 = j0 > 0 ? j0 : 0;
            i1 = i1 < nx - 1 ? i1 : nx - 1;
            j1 = j1 < ny - 1 ? j1 : ny - 1;
            const int64_t tok = ++token[0];
            for (int64_t ci = i0; ci <= i1; ci++)
                for (int64_t cj = j0; cj <= j1; cj++) {
                    const int64_t c = ci * ny + cj + 1;
                    for (int64_t x = cells[c]; x < cells[c + 1]; x++) {
                        const int64_t s = items[x];
                        if (stamp[s] == tok) continue;
                        stamp[s] = tok;
                        SIMD for (int l = 0; l < LANES; l++) M2[l] = 1;
                        if (!static_overlap(B, lo + 3 * s, hi + 3 * s, M2)) continue;
                        for (int64_t z = grp_start[k]; z < grp_start[k + 1]; z++) {
                            const int64_t g = grp_items[z];
                            if (!active[g * m + s]) continue;
                            SIMD for (int l = 0; l < LANES; l++) M3[l] = M2[l];
                            if (static_overlap(L + L_COLS * z + L_LO, lo + 3 * s, hi + 3 * s, M3) && !emit(&cd, g, s, M3)) return -1;
                        }
                    }
                }
        }
    }
    return cd.n;
}
