/* A tight reference implementation of one time step of shallowsph's DEFAULT scheme (2D or 1D,
 * float64), used to estimate what this machine can do for the same arithmetic; the
 * companion of ../shared/bench/sph_limit.c (which is the old summation scheme's limit).
 *
 * The default (formulation="riemann", pressure="blended", kernel="wendland_c2",
 * smoothing=1.3, cfl=0.3, background_depth = the scene's smallest initial depth; no artificial
 * viscosity, so no alpha or div v is kept; docs/scheme.md, rust/core/src/scheme/riemann.rs,
 * rust/core/src/equations/riemann.rs), one leapfrog kick-drift-kick step
 * (rust/core/src/integrator.rs):
 *   0. first kick and drift, v += dt/2 a, x += dt v, reflecting walls; h = max(h, 1.3 (m/A)^(1/D))
 *      (h grows with the particle's volume); the wall images (mirror particles within 2 h_max
 *      of each wall, corner images too) and the cell list over the particles and images,
 *      rebuilt by counting sort (cells 2 h_max wide), particles and images gathered in cell
 *      order (the engine's cloud; sph_limit's re-ordered copy);
 *   1. pass 1: kernel corrections B = M^-1 (Bonet & Lok), corrected depth and velocity
 *      gradients (at the old depth, half-step velocity); mirrored into the images;
 *   2. pass 2: the depth rate -A div v + the Riemann (MUSCL, minmod) depth flux weighted by the
 *      shock sensor, the fourth-order velocity gradient (pair differences less a third of the
 *      gradients' difference); the depth drifts, A += dt dA/dt; the predicted v* = v + dt/2 a;
 *   3. pass 3: B and the corrected depth gradient again, at the new depth;
 *   4. pass 4: the forces: acoustic Riemann pressure P*, fourth-order term, the blended
 *      pressure (conservative with the background pressure P0 | consistent with the adjoint
 *      coupling about the local mean pressure, weighted by each particle's largest pair
 *      sensor above a floor), the Riemann dissipation on the sensor and on the
 *      reconstructed midpoint velocity jump (normal part gated, shear part), and the next
 *      dt = min cfl h / (c + |v*|), 0.25 sqrt(h / |a|);
 *      with particle shifting after the step: each particle moves by -kappa h c dt
 *      sum_j V_j grad W_ij (kappa 0.03), weighted out where its support is cut, and its
 *      depth follows it along the corrected depth gradient;
 *   5. last kick v += dt/2 a, a finiteness check.
 * Skipped (the bench scene has none): absorbing layers, bed, friction, periodic axes. The
 * engine's rollback copy of the state (default rollback=True: x, v, a, depth, volume, h, 72 B
 * per particle in 2D) is not arithmetic; a 4th argument 1 adds it.
 *
 * The same pair arithmetic as the engine, in the engine's order (the same cloud order, the
 * same pair order), so that bench/riemann_limit_check.py agrees with it to round-off (2e-13;
 * what is left is gcc's fused multiply-adds and the reciprocals below). What makes it tight:
 * structures of arrays; the state kept in particle order and written through the particle's
 * cloud entry by the passes that own it (no copy back); the cloud holding only what the
 * neighbours read; the quantities of one particle (m / A, A c, g A^2 / 2, grad P) taken once
 * rather than per pair, one 1 / |r| and one 1 / (Z_i + Z_j) per pair; the distance test (20
 * hits in about 61 candidates in 2D, an unpredictable branch) by a branch-free compaction of
 * each cell row's candidates; the sqrt of h's volume rule instead of the engine's powf. Like
 * the engine it searches the cells again in each pass and keeps no neighbour list (the
 * engine's memory budget has no room for one). Measured and not kept: `#pragma omp simd` over
 * the hits (AVX2 gathers; 20-30 % slower here); re-ordering the state by cell every step (the
 * copy cost 15 % in 1D).
 *
 * Build: gcc -O3 -march=native -fopenmp -o riemann_limit riemann_limit.c -lm
 * Usage: OMP_NUM_THREADS=T ./riemann_limit DIM N STEPS [ROLLBACK]
 *          (prints ns per particle-step and pair-interactions/s). The scene is bench/run.py's:
 *          a square lattice dx = 1, side round(N^(1/DIM)), walls on every side, depth
 *          1 + 0.1 exp(-|x - c|^2 / 25).
 *        ./riemann_limit check FILE_IN FILE_OUT K
 *          reads a state (float64, little-endian: 16 header numbers dim, n, gravity, cfl,
 *          smoothing, background depth, lo[2], hi[2], shifting's kappa, 0...; then position (n x dim),
 *          velocity (n x dim), depth, volume, smoothing length), evaluates the rates
 *          at it as the engine does when a Simulation is made, takes K steps with the engine's
 *          adaptive dt and writes (4 numbers time, steps, next dt, bad particles; then
 *          position, velocity, depth, volume, smoothing length in the input's order).
 *          bench/riemann_limit_check.py compares it with shallowsph.  */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SENSOR_GAIN 3.0
#define NORMAL_DAMPING 1.0
#define NORMAL_GATE 10.0
#define SHEAR_DAMPING 0.3
#define BLEND_FLOOR 0.02
#define EDGE_MOMENT 0.65
#define FULL_MOMENT 0.8

static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static void *xmalloc(size_t b) { void *p = malloc(b ? b : 1); if (!p) { fprintf(stderr, "out of memory\n"); exit(1); } return p; }

/* The particles, in their own order (as the engine's state): v is the half-step velocity
 * between the kicks, a the acceleration. */
/* cg: each particle's concentration gradient at the last evaluation, for the next step's
 * shift (the engine's Engine::concentration). */
typedef struct { long n; double *x[2], *v[2], *a[2], *A, *m, *h, *cg[2]; } State;
/* Particles and wall images in cell order, what the passes read of their neighbours (the
 * engine's cloud); src: the particle an entry is (or mirrors). */
typedef struct {
  long len, cap;
  double *x[2], *vh[2], *vs[2], *A0, *A1, *m, *h, *c0, *c1;
  double *V0, *V1, *Z1, *P1, *GP[2]; /* per entry: m / A (old, new depth), A c, g A^2 / 2, grad P */
  double *B[4], *GA[2], *GV[4], *GV4[4];
  long *src; unsigned char *flip;
} Cloud;
typedef struct { long n, cap; double *x[2]; long *src; unsigned char *flip; long *k, *ks; } Ghosts;
typedef struct { double org[2], inv, R2, norm; long dims[2], ncell, cap; long *start, *fill; } Grid;
typedef struct { int dim; double g, cfl, eta, p0, lo[2], hi[2], kappa; } Params;

typedef struct {
  Params prm; State P, S; Cloud C; Ghosts G; Grid grid;
  long *cell, *order, *pos, pts_cap;
  long pairs; double t_prep, t_p[4], t_fin;
} Sim;

static void state_alloc(State *s, long n) {
  s->n = n;
  for (int a = 0; a < 2; a++) { s->x[a] = xmalloc(8 * n); s->v[a] = xmalloc(8 * n); s->a[a] = xmalloc(8 * n); }
  s->A = xmalloc(8 * n); s->m = xmalloc(8 * n); s->h = xmalloc(8 * n);
  s->cg[0] = xmalloc(8 * n); s->cg[1] = xmalloc(8 * n);
}

static void state_copy(State *d, const State *s, int dim) {
  long n = s->n;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; i++) {
    for (int a = 0; a < dim; a++) { d->x[a][i] = s->x[a][i]; d->v[a][i] = s->v[a][i]; d->a[a][i] = s->a[a][i]; }
    d->A[i] = s->A[i]; d->m[i] = s->m[i]; d->h[i] = s->h[i];
  }
}

static void cloud_reserve(Cloud *c, long len) {
  if (len <= c->cap) { c->len = len; return; }
  long cap = len + len / 8 + 64;
  double **cols[] = {&c->x[0], &c->x[1], &c->vh[0], &c->vh[1], &c->vs[0], &c->vs[1],
                     &c->A0, &c->A1, &c->m, &c->h, &c->c0, &c->c1, &c->V0, &c->V1, &c->Z1, &c->P1, &c->GP[0], &c->GP[1], &c->B[0], &c->B[1], &c->B[2], &c->B[3], &c->GA[0], &c->GA[1], &c->GV[0], &c->GV[1],
                     &c->GV[2], &c->GV[3], &c->GV4[0], &c->GV4[1], &c->GV4[2], &c->GV4[3]};
  for (size_t i = 0; i < sizeof cols / sizeof *cols; i++) { free(*cols[i]); *cols[i] = xmalloc(8 * cap); }
  free(c->src); free(c->flip);
  c->src = xmalloc(8 * cap); c->flip = xmalloc(cap);
  c->cap = cap; c->len = len;
}

static void ghost_push(Ghosts *G, const double *x, long src, unsigned char flip) {
  if (G->n == G->cap) {
    G->cap = 2 * G->cap + 1024;
    for (int a = 0; a < 2; a++) G->x[a] = realloc(G->x[a], 8 * G->cap);
    G->src = realloc(G->src, 8 * G->cap); G->flip = realloc(G->flip, G->cap);
    G->k = realloc(G->k, 8 * G->cap); G->ks = realloc(G->ks, 8 * G->cap);
    if (!G->x[0] || !G->x[1] || !G->src || !G->flip || !G->k || !G->ks) { fprintf(stderr, "out of memory\n"); exit(1); }
  }
  G->x[0][G->n] = x[0]; G->x[1][G->n] = x[1]; G->src[G->n] = src; G->flip[G->n] = flip; G->n++;
}

/* -------------------------------------------------------------------------------------------- */
/* Pair terms (rust/core/src/equations/riemann.rs, flat bed, no free edges).                    */

static inline double minmod(double a, double b) { return a * b <= 0 ? 0.0 : (fabs(a) < fabs(b) ? a : b); }

static inline double sensor(double left, double right, double jump, double du, double c_mean) {
  double mean = left + right;
  if (mean <= 0) return 1.0;
  double s = SENSOR_GAIN * (fabs(jump) * 2.0 / mean + (du > 0 ? du : 0.0) / c_mean);
  return s < 1.0 ? s : 1.0;
}

/* Wendland C2: W'(r)/r from 1/h, zero for q >= 2. */
static inline __attribute__((always_inline)) double kgrad(const int D, double r, double inv_h, double norm) {
  double q = r * inv_h;
  if (q >= 2.0) return 0.0;
  double a = 1.0 - 0.5 * q;
  double f = D == 1 ? -3.0 * a * a : -5.0 * a * a * a;
  return norm * (D == 1 ? inv_h : inv_h * inv_h) * inv_h * inv_h * f;
}

/* Wendland C2: W(r) from 1/h (the adjoint coupling's local mean pressure). */
static inline __attribute__((always_inline)) double kval(const int D, double r, double inv_h, double norm) {
  double q = r * inv_h;
  if (q >= 2.0) return 0.0;
  double a = 1.0 - 0.5 * q, a2 = a * a;
  double f = D == 1 ? a2 * a * (1.0 + 1.5 * q) : a2 * a2 * (1.0 + 2.0 * q);
  return norm * (D == 1 ? inv_h : inv_h * inv_h) * f;
}

static inline long cellc(const Grid *g, int a, double x) {
  double f = (x - g->org[a]) * g->inv;
  long c = f > 0 ? (long)f : 0;
  return c < g->dims[a] ? c : g->dims[a] - 1;
}

/* Every cloud entry j != k within the grid radius of entry k (the particle itself adds
 * nothing to any sum: r = 0), with
 * r = x_k - x_j (r0, r1), r2, rr = |r| and gk = W'(rr)/rr at the pair's mean h, in the
 * engine's order (rows of cells, then cloud order). Each row's candidates are first compacted
 * into a small buffer without a branch (the distance test is unpredictable: 21 hits in about
 * 61 candidates in 2D), then the body runs over the hits. */
#define CHUNK 512
#define PAIRS(D, cl, gr, k, ...)                                                                  \
  do {                                                                                            \
    const double hk_ = (cl)->h[k], ihk_ = 1.0 / hk_;                                              \
    const double xk0 = (cl)->x[0][k], xk1 = (D) == 2 ? (cl)->x[1][k] : 0.0;                       \
    const long ix_ = cellc((gr), 0, xk0), iy_ = (D) == 2 ? cellc((gr), 1, xk1) : 0;               \
    const long d0_ = (gr)->dims[0];                                                               \
    const double *X0_ = (cl)->x[0], *X1_ = (cl)->x[1], R2_ = (gr)->R2;                            \
    long nb_[CHUNK];                                                                              \
    double q0_[CHUNK], q1_[CHUNK], q2_[CHUNK];                                                    \
    for (long jy_ = iy_ - ((D) == 2); jy_ <= iy_ + ((D) == 2); jy_++) {                           \
      if (jy_ < 0 || jy_ >= (gr)->dims[1]) continue;                                              \
      const long c0_ = jy_ * d0_ + (ix_ > 0 ? ix_ - 1 : 0);                                       \
      const long c1_ = jy_ * d0_ + (ix_ + 1 < d0_ ? ix_ + 1 : d0_ - 1);                           \
      for (long js_ = (gr)->start[c0_], je_ = (gr)->start[c1_ + 1]; js_ < je_; js_ += CHUNK - 1) { \
        const long jn_ = je_ - js_ < CHUNK - 1 ? je_ : js_ + CHUNK - 1;                           \
        int cnt_ = 0;                                                                             \
        for (long j = js_; j < jn_; j++) {                                                        \
          const double r0 = xk0 - X0_[j], r1 = (D) == 2 ? xk1 - X1_[j] : 0.0;                     \
          const double r2 = r0 * r0 + r1 * r1;                                                    \
          nb_[cnt_] = j; q0_[cnt_] = r0; q1_[cnt_] = r1; q2_[cnt_] = r2;                          \
          cnt_ += (r2 < R2_) & (r2 > 0);                                                          \
        }                                                                                         \
        for (int t_ = 0; t_ < cnt_; t_++) {                                                       \
          const long j = nb_[t_];                                                                 \
          const double r0 = q0_[t_], r1 = q1_[t_], r2 = q2_[t_];                                  \
          const double hj_ = (cl)->h[j], ih_ = hj_ == hk_ ? ihk_ : 2.0 / (hk_ + hj_);             \
          const double rr = sqrt(r2), gk = kgrad((D), rr, ih_, (gr)->norm);                       \
          __VA_ARGS__                                                                             \
        }                                                                                         \
      }                                                                                           \
    }                                                                                             \
  } while (0)

/* Inverse of the D x D moment matrix (nalgebra's formula); the identity if singular. */
static inline __attribute__((always_inline)) void invert(const int D, const double *M, double *B) {
  if (D == 1) { if (M[0] != 0) B[0] = 1.0 / M[0]; else B[0] = 1.0; return; }
  double det = M[0] * M[3] - M[2] * M[1];
  if (det == 0) { B[0] = 1; B[1] = 0; B[2] = 0; B[3] = 1; return; }
  B[0] = M[3] / det; B[1] = -M[1] / det; B[2] = -M[2] / det; B[3] = M[0] / det;
}

/* Pass 1 (with_v) or pass 3: B, the corrected depth gradient (and velocity gradient) of real
 * entry k at depths A. */
static inline __attribute__((always_inline)) long pass_gradients(const int D, int with_v, Cloud *c, const Grid *gr, long k,
                                                                 const double *A, const double *V, double grav) {
  const double ai = A[k], vi0 = c->vh[0][k], vi1 = D == 2 ? c->vh[1][k] : 0.0;
  double M0 = 0, M1 = 0, M2 = 0, M3 = 0, dv0 = 0, dv1 = 0, dv2 = 0, dv3 = 0, da0 = 0, da1 = 0;
  long pairs = 0;
  PAIRS(D, c, gr, k, {
    const double w = V[j] * gk;
    const double ag0 = r0 * w, ag1 = r1 * w;
    const double dA_ = A[j] - ai;
    if (D == 1) {
      M0 -= ag0 * r0;
      da0 += ag0 * dA_;
      if (with_v) dv0 += (c->vh[0][j] - vi0) * ag0;
    } else {
      M0 -= ag0 * r0; M1 -= ag0 * r1; M2 -= ag1 * r0; M3 -= ag1 * r1;
      da0 += ag0 * dA_; da1 += ag1 * dA_;
      if (with_v) {
        const double e0 = c->vh[0][j] - vi0, e1 = c->vh[1][j] - vi1;
        dv0 += e0 * ag0; dv1 += e0 * ag1; dv2 += e1 * ag0; dv3 += e1 * ag1;
      }
    }
    pairs++;
  });
  const double M[4] = {M0, M1, M2, M3}, dv[4] = {dv0, dv1, dv2, dv3}, da[2] = {da0, da1};
  double B[4];
  invert(D, M, B);
  if (D == 1) {
    c->B[0][k] = B[0];
    c->GA[0][k] = B[0] * da[0];
    if (with_v) c->GV[0][k] = dv[0] * B[0];
    else c->GP[0][k] = c->GA[0][k] * (grav * ai);
  } else {
    for (int q = 0; q < 4; q++) c->B[q][k] = B[q];
    /* grad A = B^T da, grad v = dv B */
    c->GA[0][k] = B[0] * da[0] + B[2] * da[1];
    c->GA[1][k] = B[1] * da[0] + B[3] * da[1];
    if (with_v) {
      c->GV[0][k] = dv[0] * B[0] + dv[1] * B[2]; c->GV[1][k] = dv[0] * B[1] + dv[1] * B[3];
      c->GV[2][k] = dv[2] * B[0] + dv[3] * B[2]; c->GV[3][k] = dv[2] * B[1] + dv[3] * B[3];
    } else {
      c->GP[0][k] = c->GA[0][k] * (grav * ai); c->GP[1][k] = c->GA[1][k] * (grav * ai);
    }
  }
  return pairs;
}

/* The pair's MUSCL midpoint depths (x_j - x_i = -r), each side's gradient limited by minmod. */
#define MIDPOINT(D, GAk0, GAk1, GAj0, GAj1, ai, aj)                                               \
  const double jump0_ = (aj) - (ai);                                                              \
  const double left = (ai) + 0.5 * minmod(-((GAk0) * r0 + ((D) == 2 ? (GAk1) * r1 : 0.0)), jump0_); \
  const double right = (aj) - 0.5 * minmod(-((GAj0) * r0 + ((D) == 2 ? (GAj1) * r1 : 0.0)), jump0_); \
  const double jump = left - right;

/* Pass 2 at real entry k: the fourth-order velocity gradient, the depth rate, the drift. */
static inline __attribute__((always_inline)) void pass_continuity(const int D, Cloud *c, State *P, const Grid *gr, long k,
                                                                  double grav, int advance, double dt) {
  const double third = 1.0 / 3.0;
  const double ai = c->A0[k], vi0 = c->vh[0][k], vi1 = D == 2 ? c->vh[1][k] : 0.0, ck = c->c0[k];
  const double gk0 = c->GA[0][k], gk1 = D == 2 ? c->GA[1][k] : 0.0;
  double gv[4];
  for (int q = 0; q < D * D; q++) gv[q] = c->GV[q][k];
  double dv0 = 0, dv1 = 0, dv2 = 0, dv3 = 0, flux = 0;
  PAIRS(D, c, gr, k, {
    const double aj = c->A0[j], area = c->V0[j];
    MIDPOINT(D, gk0, gk1, c->GA[0][j], (D == 2 ? c->GA[1][j] : 0.0), ai, aj)
    const double e0 = c->vh[0][j] - vi0, e1 = D == 2 ? c->vh[1][j] - vi1 : 0.0;
    /* u_L - u_R along n = -r / |r|: (v_i - v_j) . n, > 0 when the pair compresses */
    const double du = (e0 * r0 + e1 * r1) / rr;
    const double s = sensor(left, right, jump, du, 0.5 * (ck + c->c0[j]));
    const double w = area * gk, ag0 = r0 * w, ag1 = r1 * w;
    const double t = third * (1.0 - s);
    if (D == 1) {
      const double d0 = e0 + (c->GV[0][j] - gv[0]) * r0 * t;
      dv0 += d0 * ag0;
    } else {
      const double d0 = e0 + ((c->GV[0][j] - gv[0]) * r0 + (c->GV[1][j] - gv[1]) * r1) * t;
      const double d1 = e1 + ((c->GV[2][j] - gv[2]) * r0 + (c->GV[3][j] - gv[3]) * r1) * t;
      dv0 += d0 * ag0; dv1 += d0 * ag1; dv2 += d1 * ag0; dv3 += d1 * ag1;
    }
    const double impedance = left * sqrt(grav * left) + right * sqrt(grav * right);
    if (impedance > 0) {
      const double p_jump = 0.5 * grav * (left + right) * jump;
      flux -= area * 2.0 * s * p_jump / impedance * gk * rr;
    }
  });
  const double dv[4] = {dv0, dv1, dv2, dv3};
  double G[4], div;
  if (D == 1) {
    G[0] = dv[0] * c->B[0][k];
    div = G[0];
  } else {
    const double b0 = c->B[0][k], b1 = c->B[1][k], b2 = c->B[2][k], b3 = c->B[3][k];
    G[0] = dv[0] * b0 + dv[1] * b2; G[1] = dv[0] * b1 + dv[1] * b3;
    G[2] = dv[2] * b0 + dv[3] * b2; G[3] = dv[2] * b1 + dv[3] * b3;
    div = G[0] + G[3];
  }
  for (int q = 0; q < D * D; q++) c->GV4[q][k] = G[q];
  const double dA = -ai * flux - ai * div;
  const long i = c->src[k];
  /* The drift of the depth and the predicted velocity the forces see. */
  const double a1 = advance ? ai + dt * dA : ai;
  P->A[i] = a1;
  const double c1 = sqrt(grav * a1);
  c->A1[k] = a1; c->c1[k] = c1; c->V1[k] = c->m[k] / a1; c->Z1[k] = a1 * c1; c->P1[k] = 0.5 * grav * a1 * a1;
  for (int a = 0; a < D; a++) c->vs[a][k] = advance ? c->vh[a][k] + P->a[a][i] * (0.5 * dt) : c->vh[a][k];
}

/* Pass 4 at real entry k: the acceleration; returns the particle's stable dt. */
static inline __attribute__((always_inline)) double pass_force(const int D, Cloud *c, State *P, const Grid *gr, long k,
                                                               const Params *prm) {
  const double p0 = prm->p0, third = 1.0 / 3.0;
  const double ai = c->A1[k], ck = c->c1[k];
  const double vi0 = c->vs[0][k], vi1 = D == 2 ? c->vs[1][k] : 0.0;
  const double pi = c->P1[k], zi = c->Z1[k];
  const double gk0 = c->GA[0][k], gk1 = D == 2 ? c->GA[1][k] : 0.0;
  const double gp0 = c->GP[0][k], gp1 = D == 2 ? c->GP[1][k] : 0.0;
  /* bi = B_k^T */
  double bi[4] = {0}, gv[4] = {0};
  if (D == 1) { bi[0] = c->B[0][k]; } else { bi[0] = c->B[0][k]; bi[1] = c->B[2][k]; bi[2] = c->B[1][k]; bi[3] = c->B[3][k]; }
  for (int q = 0; q < D * D; q++) gv[q] = c->GV4[q][k];
  double sh0 = 0, sh1 = 0, co0 = 0, co1 = 0, cs0 = 0, cs1 = 0, smax = 0;
  /* The adjoint coupling: sum_j V_j B-bar grad W, and the local mean pressure's sums. */
  double ge0 = 0, ge1 = 0, wsum = 0, wpsum = 0;
  /* Particle shifting's concentration gradient sum_j V_j grad W_ij (equations/shifting.rs). */
  double cg0 = 0, cg1 = 0;
  PAIRS(D, c, gr, k, {
    const double aj = c->A1[j], cj = c->c1[j], pj = c->P1[j], zj = c->Z1[j];
    const double inv_r = 1.0 / rr, n0 = -r0 * inv_r, n1 = D == 2 ? -r1 * inv_r : 0.0;
    const double vj0 = c->vs[0][j], vj1 = D == 2 ? c->vs[1][j] : 0.0;
    const double du = (vi0 - vj0) * n0 + (vi1 - vj1) * n1;
    MIDPOINT(D, gk0, gk1, c->GA[0][j], (D == 2 ? c->GA[1][j] : 0.0), ai, aj)
    const double s = sensor(left, right, jump, du, 0.5 * (ck + cj));
    smax = s > smax ? s : smax;
    const double smooth = 1.0 - s;
    /* The reconstructed midpoint jump v_L - v_R = v_j - v_i + (grad v_i + grad v_j) r / 2. */
    double j0, j1 = 0;
    if (D == 1) {
      j0 = vj0 - vi0 + (gv[0] + c->GV4[0][j]) * r0 * 0.5;
    } else {
      j0 = vj0 - vi0 + ((gv[0] + c->GV4[0][j]) * r0 + (gv[1] + c->GV4[1][j]) * r1) * 0.5;
      j1 = vj1 - vi1 + ((gv[2] + c->GV4[2][j]) * r0 + (gv[3] + c->GV4[3][j]) * r1) * 0.5;
    }
    const double normal = -(j0 * n0 + j1 * n1);
    const double gate = NORMAL_GATE * s < 1.0 ? NORMAL_GATE * s : 1.0;
    const double inv_z = 1.0 / (zi + zj), z = 2.0 * zi * zj * inv_z;
    const double dissipation = z * (s * du + smooth * gate * NORMAL_DAMPING * normal);
    const double area = c->V1[j];
    cg0 += r0 * (area * gk); cg1 += r1 * (area * gk);
    /* grad_bar = (B_i^T + B_j^T) r g / 2 */
    const double hg = 0.5 * gk, q0 = r0 * hg, q1 = r1 * hg;
    double gb0, gb1 = 0;
    if (D == 1) {
      gb0 = (bi[0] + c->B[0][j]) * q0;
    } else {
      gb0 = (bi[0] + c->B[0][j]) * q0 + (bi[1] + c->B[2][j]) * q1;
      gb1 = (bi[2] + c->B[1][j]) * q0 + (bi[3] + c->B[3][j]) * q1;
    }
    const double t0 = j0 + n0 * normal, t1 = j1 + n1 * normal;
    const double wd = area * dissipation, ws = area * z * smooth * SHEAR_DAMPING * fabs(gk) * rr;
    sh0 += gb0 * wd - t0 * ws;
    sh1 += gb1 * wd - t1 * ws;
    const double p_star = (zj * pi + zi * pj) * inv_z;
    const double high = ((c->GP[0][j] - gp0) * r0 + (D == 2 ? (c->GP[1][j] - gp1) * r1 : 0.0)) * (third * smooth);
    const double wc = area * (2.0 * (p_star - p0) + high);
    co0 += gb0 * wc; co1 += gb1 * wc;
    const double wk = area * gk * (2.0 * (p_star - pi) + high);
    cs0 += r0 * wk; cs1 += r1 * wk;
    ge0 += gb0 * area; ge1 += gb1 * area;
    const double w = kval(D, rr, ih_, gr->norm) * area;
    wpsum += w * (pj - pi); wsum += w;
  });
  /* equations/riemann.rs adjoint_coupling: 2 (P_i - P-tilde_i) G_i on the consistent side. */
  {
    const double hk = c->h[k], ihk = 1.0 / hk;
    const double w0 = gr->norm * (D == 1 ? ihk : ihk * ihk) * c->V1[k];
    const double cp = -2.0 * wpsum / (wsum + w0); /* 2 (P_i - P-tilde_i) */
    ge0 *= cp; ge1 *= cp;
  }
  /* The blend's floor (equations/riemann.rs BLEND_FLOOR): no conservative sum in smooth flow. */
  smax = (smax - BLEND_FLOOR) / (1.0 - BLEND_FLOOR);
  smax = smax > 0 ? smax : 0.0;
  double a0, a1 = 0;
  if (D == 1) {
    a0 = -(sh0 + co0 * smax + (bi[0] * cs0 + ge0) * (1.0 - smax)) / ai;
  } else {
    a0 = -(sh0 + (co0 * smax + (bi[0] * cs0 + bi[1] * cs1 + ge0) * (1.0 - smax))) / ai;
    a1 = -(sh1 + (co1 * smax + (bi[2] * cs0 + bi[3] * cs1 + ge1) * (1.0 - smax))) / ai;
  }
  P->a[0][c->src[k]] = a0;
  if (D == 2) P->a[1][c->src[k]] = a1;
  if (prm->kappa > 0) { P->cg[0][c->src[k]] = cg0; if (D == 2) P->cg[1][c->src[k]] = cg1; }
  /* integrator::stable_dt with the predicted velocity and the new depth */
  const double speed = sqrt(vi0 * vi0 + vi1 * vi1);
  const double courant = prm->cfl * c->h[k] / (ck + speed);
  const double an = sqrt(a0 * a0 + a1 * a1);
  if (an > 0) { double d = 0.25 * sqrt(c->h[k] / an); return courant < d ? courant : d; }
  return courant;
}

/* The passes specialised per dimension (D a literal in each, so the pair loops are unrolled;
 * the OpenMP regions below see D only at run time). */
static long pg1(Cloud *c, const Grid *g, long k, const double *A, const double *V, double grav, int v) { return pass_gradients(1, v, c, g, k, A, V, grav); }
static long pg2(Cloud *c, const Grid *g, long k, const double *A, const double *V, double grav, int v) { return pass_gradients(2, v, c, g, k, A, V, grav); }
static void pc1(Cloud *c, State *P, const Grid *g, long k, double grav, int adv, double dt) { pass_continuity(1, c, P, g, k, grav, adv, dt); }
static void pc2(Cloud *c, State *P, const Grid *g, long k, double grav, int adv, double dt) { pass_continuity(2, c, P, g, k, grav, adv, dt); }
static double pf1(Cloud *c, State *P, const Grid *g, long k, const Params *p) { return pass_force(1, c, P, g, k, p); }
static double pf2(Cloud *c, State *P, const Grid *g, long k, const Params *p) { return pass_force(2, c, P, g, k, p); }

/* -------------------------------------------------------------------------------------------- */
/* The step (rust/core/src/integrator.rs, scheme/riemann.rs, neighbours/, boundary/).           */

static inline double sgn(unsigned char flip, int a) { return (flip >> a) & 1 ? -1.0 : 1.0; }

/* Each wall image's B and depth gradient (and velocity gradient `GV`) from its particle's. */
static void mirror_gradients(const int D, Sim *s, double **GV) {
  Cloud *c = &s->C; Ghosts *G = &s->G;
#pragma omp parallel for schedule(static)
  for (long g = 0; g < G->n; g++) {
    const long k = G->k[g], ks = G->ks[g];
    const unsigned char f = G->flip[g];
    for (int a = 0; a < D; a++) {
      c->GA[a][k] = sgn(f, a) * c->GA[a][ks];
      if (!GV) c->GP[a][k] = sgn(f, a) * c->GP[a][ks];
      for (int b = 0; b < D; b++) {
        const double w = sgn(f, a) * sgn(f, b);
        c->B[a * D + b][k] = c->B[a * D + b][ks] * w;
        if (GV) GV[a * D + b][k] = GV[a * D + b][ks] * w;
      }
    }
  }
}

/* Wall images of the particles within R of each wall; corners get the images across both
 * walls and the corner image (boundary::Ghosts::build). */
static void build_ghosts(const int D, Sim *s, double R) {
  State *P = &s->P; Ghosts *G = &s->G;
  G->n = 0;
  for (int a = 0; a < D; a++) {
    const long count = G->n;
    for (int side = 0; side < 2; side++) {
      const double wall = side ? s->prm.hi[a] : s->prm.lo[a];
      for (long i = 0; i < P->n; i++)
        if (fabs(P->x[a][i] - wall) < R) {
          double x[2] = {P->x[0][i], D == 2 ? P->x[1][i] : 0.0};
          x[a] = wall + wall - x[a];
          ghost_push(G, x, i, (unsigned char)(1 << a));
        }
      for (long g = 0; g < count; g++)
        if (fabs(G->x[a][g] - wall) < R) {
          double x[2] = {G->x[0][g], G->x[1][g]};
          x[a] = wall + wall - x[a];
          ghost_push(G, x, G->src[g], (unsigned char)(G->flip[g] | (1 << a)));
        }
    }
  }
}

/* The cell grid over the box grown by R (walls), cells R wide; particles and images sorted
 * into it by counting sort and gathered into the cloud at the depths, volumes, smoothing
 * lengths and velocities of the state (images: mirrored velocities). */
static void build_cloud(const int D, Sim *s, double R) {
  State *P = &s->P; Ghosts *G = &s->G; Grid *gr = &s->grid; Cloud *c = &s->C;
  const long n = P->n;
  build_ghosts(D, s, R);
  const long len = n + G->n;
  gr->ncell = 1;
  for (int a = 0; a < 2; a++) {
    if (a < D) {
      const double lo = s->prm.lo[a] - R, hi = s->prm.hi[a] + R, cells = ceil((hi - lo) / R);
      gr->dims[a] = cells > 1 ? (long)cells : 1;
      gr->org[a] = lo;
    } else {
      gr->dims[a] = 1; gr->org[a] = 0;
    }
    gr->ncell *= gr->dims[a];
  }
  gr->inv = 1.0 / R; gr->R2 = R * R;
  if (gr->ncell + 1 > gr->cap) {
    gr->cap = 2 * (gr->ncell + 1);
    free(gr->start); free(gr->fill);
    gr->start = xmalloc(8 * gr->cap); gr->fill = xmalloc(8 * gr->cap);
  }
  if (len > s->pts_cap) {
    s->pts_cap = len + len / 8 + 64;
    free(s->cell); free(s->order); free(s->pos);
    s->cell = xmalloc(8 * s->pts_cap); s->order = xmalloc(8 * s->pts_cap); s->pos = xmalloc(8 * s->pts_cap);
  }
  long *cell = s->cell, *order = s->order, *pos = s->pos, *start = gr->start, *fill = gr->fill;
#pragma omp parallel for schedule(static)
  for (long p = 0; p < len; p++) {
    const double x0 = p < n ? P->x[0][p] : G->x[0][p - n];
    const double x1 = D == 2 ? (p < n ? P->x[1][p] : G->x[1][p - n]) : 0.0;
    cell[p] = (D == 2 ? cellc(gr, 1, x1) * gr->dims[0] : 0) + cellc(gr, 0, x0);
  }
  memset(start, 0, 8 * (gr->ncell + 1));
  for (long p = 0; p < len; p++) start[cell[p] + 1]++;
  for (long q = 0; q < gr->ncell; q++) start[q + 1] += start[q];
  memcpy(fill, start, 8 * gr->ncell);
  for (long p = 0; p < len; p++) { const long k = fill[cell[p]]++; order[k] = p; pos[p] = k; }
  cloud_reserve(c, len);
  const double grav = s->prm.g;
#pragma omp parallel for schedule(static)
  for (long k = 0; k < len; k++) {
    const long p = order[k];
    const long i = p < n ? p : G->src[p - n];
    const unsigned char f = p < n ? 0 : G->flip[p - n];
    for (int a = 0; a < D; a++) {
      c->x[a][k] = p < n ? P->x[a][i] : G->x[a][p - n];
      c->vh[a][k] = sgn(f, a) * P->v[a][i];
    }
    c->A0[k] = P->A[i]; c->m[k] = P->m[i]; c->h[k] = P->h[i];
    c->c0[k] = sqrt(grav * P->A[i]); c->V0[k] = P->m[i] / P->A[i];
    c->src[k] = i; c->flip[k] = f;
  }
#pragma omp parallel for schedule(static)
  for (long g = 0; g < G->n; g++) { G->k[g] = pos[n + g]; G->ks[g] = pos[G->src[g]]; }
}

/* The four passes at the cloud's positions; with `advance`, the depth drifts over dt and the
 * forces see the predicted velocity. Returns the next dt. */
static double evaluate(const int D, Sim *s, int advance, double dt) {
  Cloud *c = &s->C; Grid *gr = &s->grid; Ghosts *G = &s->G; State *P = &s->P;
  const long len = c->len;
  const double grav = s->prm.g;
  double t0 = now();
  long pairs = 0;
  /* pass 1 */
#pragma omp parallel for schedule(static) reduction(+ : pairs)
  for (long k = 0; k < len; k++)
    if (!c->flip[k]) pairs += D == 2 ? pg2(c, gr, k, c->A0, c->V0, grav, 1) : pg1(c, gr, k, c->A0, c->V0, grav, 1);
  mirror_gradients(D, s, c->GV);
  double t1 = now();
  /* pass 2 */
#pragma omp parallel for schedule(static)
  for (long k = 0; k < len; k++)
    if (!c->flip[k]) { if (D == 2) pc2(c, P, gr, k, grav, advance, dt); else pc1(c, P, gr, k, grav, advance, dt); }
#pragma omp parallel for schedule(static)
  for (long g = 0; g < G->n; g++) {
    const long k = G->k[g], ks = G->ks[g];
    const unsigned char f = G->flip[g];
    c->A1[k] = c->A1[ks]; c->c1[k] = c->c1[ks];
    c->V1[k] = c->V1[ks]; c->Z1[k] = c->Z1[ks]; c->P1[k] = c->P1[ks];
    for (int a = 0; a < D; a++) {
      c->vs[a][k] = sgn(f, a) * c->vs[a][ks];
      for (int b = 0; b < D; b++) c->GV4[a * D + b][k] = c->GV4[a * D + b][ks] * (sgn(f, a) * sgn(f, b));
    }
  }
  double t2 = now();
  /* pass 3 */
#pragma omp parallel for schedule(static)
  for (long k = 0; k < len; k++)
    if (!c->flip[k]) { if (D == 2) pg2(c, gr, k, c->A1, c->V1, grav, 0); else pg1(c, gr, k, c->A1, c->V1, grav, 0); }
  mirror_gradients(D, s, NULL);
  double t3 = now();
  /* pass 4 */
  double dt_next = INFINITY;
#pragma omp parallel for schedule(static) reduction(min : dt_next)
  for (long k = 0; k < len; k++)
    if (!c->flip[k]) {
      const double d = D == 2 ? pf2(c, P, gr, k, &s->prm) : pf1(c, P, gr, k, &s->prm);
      dt_next = d < dt_next ? d : dt_next;
    }
  double t4 = now();
  s->pairs += pairs;
  s->t_p[0] += t1 - t0; s->t_p[1] += t2 - t1; s->t_p[2] += t3 - t2; s->t_p[3] += t4 - t3;
  return dt_next;
}

/* The last kick and the finiteness check; returns the count of bad particles. */
static long finish(const int D, Sim *s, double dt) {
  State *P = &s->P;
  long bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad)
  for (long i = 0; i < P->n; i++) {
    int ok = P->A[i] > 0 && isfinite(P->A[i]);
    for (int a = 0; a < D; a++) {
      const double v = P->v[a][i] + P->a[a][i] * (0.5 * dt);
      P->v[a][i] = v;
      ok = ok && isfinite(v) && isfinite(P->x[a][i]);
    }
    bad += !ok;
  }
  return bad;
}

static double h_max(Sim *s) {
  double hm = 0;
  const State *P = &s->P;
#pragma omp parallel for schedule(static) reduction(max : hm)
  for (long i = 0; i < P->n; i++) hm = P->h[i] > hm ? P->h[i] : hm;
  return hm;
}

/* t = 0: the rates at the initial state (Scheme::start), no drift. Returns the first dt. */
static double start(const int D, Sim *s) {
  build_cloud(D, s, 2.0 * h_max(s));
  return evaluate(D, s, 0, 0.0);
}

/* One leapfrog step of length dt; returns the next dt (*bad: particles not finite). */
/* Engine::shift at the step's start, on the last evaluation's cloud (equations/shifting.rs):
 * dr = -kappa h c dt grad C, weighted out where the support is cut (equations/riemann.rs
 * full_support: 1 / the largest eigenvalue of B is M's smallest), A += grad A . dr. */
static void shift(const int D, Sim *s, double dt) {
  Cloud *c = &s->C; State *P = &s->P;
  const double kappa = s->prm.kappa, grav = s->prm.g;
#pragma omp parallel for schedule(static)
  for (long k = 0; k < c->len; k++) {
    if (c->flip[k]) continue;
    const long i = c->src[k];
    double largest;
    if (D == 1) {
      largest = c->B[0][k];
    } else {
      const double b0 = c->B[0][k], b3 = c->B[3][k];
      const double hb = 0.5 * (c->B[1][k] + c->B[2][k]), dev = 0.5 * (b0 - b3);
      largest = (b0 + b3) - (0.5 * (b0 + b3) - sqrt(dev * dev + hb * hb));
    }
    double w = 0;
    if (largest > 0) {
      w = (1.0 / largest - EDGE_MOMENT) / (FULL_MOMENT - EDGE_MOMENT);
      w = w > 0 ? (w < 1 ? w : 1) : 0;
    }
    const double f = -kappa * c->h[k] * sqrt(grav * P->A[i]) * dt;
    const double d0 = P->cg[0][i] * f * w, d1 = D == 2 ? P->cg[1][i] * f * w : 0.0;
    P->A[i] += c->GA[0][k] * d0 + (D == 2 ? c->GA[1][k] * d1 : 0.0);
    P->x[0][i] += d0;
    if (D == 2) P->x[1][i] += d1;
  }
}

static double step(const int D, Sim *s, double dt, long *bad) {
  State *P = &s->P;
  const double eta = s->prm.eta;
  double t0 = now(), hm = 0;
  if (s->prm.kappa > 0) shift(D, s, dt);
#pragma omp parallel for schedule(static) reduction(max : hm)
  for (long i = 0; i < P->n; i++) {
    for (int a = 0; a < D; a++) {
      double v = P->v[a][i] + P->a[a][i] * (0.5 * dt);
      double x = P->x[a][i] + v * dt;
      /* Domain::enforce: reflect at the walls */
      const double lo = s->prm.lo[a], hi = s->prm.hi[a];
      int crossed = 0;
      if (x < lo) { x = lo + (lo - x); crossed = 1; }
      if (x > hi) { x = hi - (x - hi); crossed = 1; }
      if (crossed) { x = x > lo ? x : lo; x = x < hi ? x : hi; v = -v; }
      P->v[a][i] = v; P->x[a][i] = x;
    }
    /* scheme::riemann::follow_spacing: h grows with the particle's volume (the engine's
     * powf(1 / D) is the square root in 2D, the identity in 1D) */
    const double h = eta * (D == 2 ? sqrt(P->m[i] / P->A[i]) : P->m[i] / P->A[i]);
    if (h > P->h[i]) P->h[i] = h;
    hm = P->h[i] > hm ? P->h[i] : hm;
  }
  build_cloud(D, s, 2.0 * hm);
  double t1 = now();
  s->t_prep += t1 - t0;
  double next = evaluate(D, s, 1, dt);
  double t2 = now();
  *bad = finish(D, s, dt);
  s->t_fin += now() - t2;
  return next;
}

static void sim_init(Sim *s, int dim, long n) {
  memset(s, 0, sizeof *s);
  s->prm.dim = dim;
  state_alloc(&s->P, n);
  for (long i = 0; i < n; i++)
    for (int a = 0; a < 2; a++) { s->P.x[a][i] = s->P.v[a][i] = s->P.a[a][i] = 0; }
  s->grid.norm = dim == 2 ? 7.0 / (4.0 * M_PI) : 5.0 / 8.0; /* Wendland C2 */
}

/* -------------------------------------------------------------------------------------------- */

static int check(const char *in, const char *out, int steps) {
  FILE *f = fopen(in, "rb");
  if (!f) { perror(in); return 1; }
  double hd[16];
  if (fread(hd, 8, 16, f) != 16) { fprintf(stderr, "%s: short header\n", in); return 1; }
  int dim = (int)hd[0];
  long n = (long)hd[1];
  if (dim != 1 && dim != 2) { fprintf(stderr, "dim must be 1 or 2\n"); return 1; }
  Sim s;
  sim_init(&s, dim, n);
  s.prm.g = hd[2]; s.prm.cfl = hd[3]; s.prm.eta = hd[4];
  s.prm.p0 = 0.5 * hd[2] * hd[5] * hd[5];
  s.prm.kappa = hd[10];
  s.prm.lo[0] = hd[6]; s.prm.lo[1] = hd[7]; s.prm.hi[0] = hd[8]; s.prm.hi[1] = hd[9];
  double *buf = xmalloc(8 * n * dim);
  int okr = fread(buf, 8, n * dim, f) == (size_t)(n * dim);
  for (long i = 0; i < n; i++) for (int a = 0; a < dim; a++) s.P.x[a][i] = buf[i * dim + a];
  okr = okr && fread(buf, 8, n * dim, f) == (size_t)(n * dim);
  for (long i = 0; i < n; i++) for (int a = 0; a < dim; a++) s.P.v[a][i] = buf[i * dim + a];
  double *cols[] = {s.P.A, s.P.m, s.P.h};
  for (int q = 0; q < 3; q++) okr = okr && fread(cols[q], 8, n, f) == (size_t)n;
  fclose(f);
  if (!okr) { fprintf(stderr, "%s: short data\n", in); return 1; }
  double dt = start(dim, &s), t = 0;
  long bad = 0;
  for (int k = 0; k < steps; k++) { long b; double next = step(dim, &s, dt, &b); t += dt; dt = next; bad += b; }
  double *res = xmalloc(8 * n * (2 * dim + 3));
  for (long i = 0; i < n; i++) {
    for (int a = 0; a < dim; a++) { res[i * dim + a] = s.P.x[a][i]; res[n * dim + i * dim + a] = s.P.v[a][i]; }
    res[2 * n * dim + i] = s.P.A[i]; res[2 * n * dim + n + i] = s.P.m[i];
    res[2 * n * dim + 2 * n + i] = s.P.h[i];
  }
  f = fopen(out, "wb");
  if (!f) { perror(out); return 1; }
  double oh[4] = {t, (double)steps, dt, (double)bad};
  fwrite(oh, 8, 4, f);
  fwrite(res, 8, n * (2 * dim + 3), f);
  fclose(f);
  return 0;
}

int main(int argc, char **argv) {
  if (argc > 1 && strcmp(argv[1], "check") == 0) {
    if (argc < 5) { fprintf(stderr, "usage: %s check FILE_IN FILE_OUT K\n", argv[0]); return 2; }
    return check(argv[2], argv[3], atoi(argv[4]));
  }
  int dim = argc > 1 ? atoi(argv[1]) : 2;
  long n_req = argc > 2 ? atol(argv[2]) : 100000;
  int steps = argc > 3 ? atoi(argv[3]) : 20;
  int rollback = argc > 4 ? atoi(argv[4]) : 0;
  if (dim != 1 && dim != 2) { fprintf(stderr, "DIM must be 1 or 2\n"); return 2; }
  /* bench/run.py's scene: side round(N^(1/D)), dx = 1, walls, depth 1 + 0.1 exp(-r^2 / 25) */
  long nx = dim == 2 ? (long)floor(sqrt((double)n_req) + 0.5) : n_req, n = dim == 2 ? nx * nx : nx;
  double L = (double)nx;
  Sim s;
  sim_init(&s, dim, n);
  s.prm.g = 9.81; s.prm.cfl = 0.3; s.prm.eta = 1.3; s.prm.kappa = 0.03; /* options.SHIFTING */
  s.prm.lo[0] = s.prm.lo[1] = 0; s.prm.hi[0] = s.prm.hi[1] = L;
  double hmin = INFINITY;
  for (long j = 0; j < (dim == 2 ? nx : 1); j++)
    for (long i = 0; i < nx; i++) {
      long k = j * nx + i;
      double X = i + 0.5, Y = dim == 2 ? j + 0.5 : 0;
      double r2 = (X - 0.5 * L) * (X - 0.5 * L) + (dim == 2 ? (Y - 0.5 * L) * (Y - 0.5 * L) : 0);
      s.P.x[0][k] = X; s.P.x[1][k] = Y;
      s.P.A[k] = 1.0 + 0.1 * exp(-r2 / 25.0);
      s.P.m[k] = s.P.A[k] * 1.0; /* depth x area, area = dx^D = 1 */
      s.P.h[k] = 1.3;            /* smoothing x area^(1/D) */
      hmin = s.P.A[k] < hmin ? s.P.A[k] : hmin;
    }
  s.prm.p0 = 0.5 * s.prm.g * hmin * hmin; /* background depth: the smallest initial depth */
  if (rollback) state_alloc(&s.S, n);
  double dt = start(dim, &s);
  s.pairs = 0; s.t_prep = s.t_fin = 0; for (int q = 0; q < 4; q++) s.t_p[q] = 0;
  double t_roll = 0, t0 = now();
  long bad = 0;
  for (int k = 0; k < steps; k++) {
    if (rollback) { double tr = now(); state_copy(&s.S, &s.P, dim); t_roll += now() - tr; }
    long b; dt = step(dim, &s, dt, &b); bad += b;
  }
  double el = now() - t0, tp = s.t_p[0] + s.t_p[1] + s.t_p[2] + s.t_p[3];
  double dsum = 0; for (long i = 0; i < n; i++) dsum += s.P.A[i];
  printf("dim=%d n=%ld steps=%d threads=%d  ns/particle-step=%.1f  pairs/particle=%.1f  Mpair/s(4 passes)=%.1f  "
         "prep=%.0f%% pass1=%.0f%% pass2=%.0f%% pass3=%.0f%% pass4=%.0f%% kick=%.0f%% rollback=%.0f%%  mean_depth=%.6f%s\n",
         dim, n, steps, omp_get_max_threads(), 1e9 * el / ((double)n * steps), (double)s.pairs / ((double)n * steps),
         1e-6 * 4.0 * s.pairs / tp, 100 * s.t_prep / el, 100 * s.t_p[0] / el, 100 * s.t_p[1] / el, 100 * s.t_p[2] / el,
         100 * s.t_p[3] / el, 100 * s.t_fin / el, 100 * t_roll / el, dsum / n, bad ? "  NOT FINITE" : "");
  return 0;
}
