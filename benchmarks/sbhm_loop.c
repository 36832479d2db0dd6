/*
 * sbhm_loop.c -- a plain C baseline of one SBHM "paper run" (benchmarks/run.py).
 *
 * The same equations as sbhm's compiled Euler kernel (src/sbhm/solvers/kernel/,
 * docs/physics.md): nodes with inverse masses (node 0 the driven base), elements
 * lower -> upper with a tabulated stiffness k(delta) (linear interpolation, linear
 * extrapolation beyond both ends; force k(delta)*delta) and a linear damper, either
 * bilateral (spring-damper) or a compression-only contact with a gap; gravity on every
 * mass; base motion as piecewise-constant acceleration with exact integrals (the
 * upthrow); explicit Euler u <- u + dt v_old, v <- v + dt a(u_old, v_old) from
 * t = -n_settle dt to n_window dt; peaks of every element force over the window
 * (rows: initial, max compression, its time, max tension magnitude, its time).
 *
 * Input (stdin, whitespace separated; benchmarks/run.py writes it from
 * sbhm.load_model("sbhm") at run time, nothing is hard-coded here):
 *   dt n_settle n_window repeats
 *   n_nodes   minv[0..n_nodes-1]
 *   n_elements, then per element:
 *     lower upper kind(0 spring-damper, 1 contact) damping gap n_table x_0 k_0 ... x_n-1 k_n-1
 *   n_knots, then per knot: t_j a_j      (acceleration a_j on [t_j, t_j+1), last one open)
 *   u_init[0..n_nodes-1]   v_init[0..n_nodes-1]
 *
 * Output (stdout): "loop_seconds <best of repeats>", "steps <n>", then per element
 * "peak <e> initial maxc t_maxc maxt t_maxt" with 17 significant digits.
 *
 * Build: cc -O2 sbhm_loop.c -o sbhm_loop   (no -ffast-math: the results must agree with
 * the kernel to rounding).
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define MAXN 16
#define MAXE 32
#define MAXT 1024
#define MAXK 64

static const double G = 9.80665; /* standard gravity [m/s^2] */

static int nn, ne, nk;
static double minv[MAXN];
static int e_lo[MAXE], e_up[MAXE], e_kind[MAXE], e_off[MAXE], e_n[MAXE];
static double e_c[MAXE], e_gap[MAXE];
static double tx[MAXT], ty[MAXT];
static double kt[MAXK], ka[MAXK], kvel[MAXK], kdisp[MAXK];
static double u_init[MAXN], v_init[MAXN];

static void fail(const char *what)
{
    fprintf(stderr, "sbhm_loop: bad input (%s)\n", what);
    exit(2);
}

static double read_double(void)
{
    double x;
    if (scanf("%lf", &x) != 1) fail("expected a number");
    return x;
}

static long read_long(void)
{
    long x;
    if (scanf("%ld", &x) != 1) fail("expected an integer");
    return x;
}

/* stiffness table of element e at x: linear interpolation, linear extrapolation */
static double interp(int e, double x)
{
    int off = e_off[e], n = e_n[e], j;
    if (x <= tx[off]) {
        j = off;
    } else if (x >= tx[off + n - 1]) {
        j = off + n - 2;
    } else {
        int lo = off, hi = off + n - 1;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (tx[mid] <= x) lo = mid; else hi = mid;
        }
        j = lo;
    }
    return ty[j] + (ty[j + 1] - ty[j]) / (tx[j + 1] - tx[j]) * (x - tx[j]);
}

/* element force, compression positive */
static double element_force(int e, double delta, double rate)
{
    if (e_kind[e] == 0) return interp(e, delta) * delta + e_c[e] * rate;
    double x = delta - e_gap[e];
    if (x <= 0.0) return 0.0; /* an open contact transmits nothing */
    double f = interp(e, x) * x + e_c[e] * rate;
    return f > 0.0 ? f : 0.0; /* and never pulls */
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void run(double dt, long n_settle, long n_window, double peaks[5][MAXE])
{
    double u[MAXN], v[MAXN], acc[MAXN], force[MAXE];
    double ttol = 1e-6 * dt;
    int seg = -1;
    long n_total = n_settle + n_window;
    for (int i = 0; i < nn; i++) { u[i] = u_init[i]; v[i] = v_init[i]; }
    for (int r = 0; r < 5; r++) for (int e = 0; e < ne; e++) peaks[r][e] = 0.0;
    for (long k = 0; k <= n_total; k++) {
        double t = (double)(k - n_settle) * dt;
        /* base motion: segment with knot <= t (within ttol), exact integrals */
        while (seg + 1 < nk && t + ttol >= kt[seg + 1]) seg++;
        if (seg < 0) {
            u[0] = 0.0; v[0] = 0.0;
        } else {
            double tau = t - kt[seg];
            v[0] = kvel[seg] + tau * ka[seg];
            u[0] = kdisp[seg] + tau * (kvel[seg] + tau * (0.5 * ka[seg]));
        }
        /* forces and accelerations: m a = sum(F up) - sum(F down) - m g */
        for (int i = 1; i < nn; i++) acc[i] = -G;
        for (int e = 0; e < ne; e++) {
            int lo = e_lo[e], up = e_up[e];
            double f = element_force(e, u[lo] - u[up], v[lo] - v[up]);
            force[e] = f;
            acc[up] += f * minv[up];
            acc[lo] -= f * minv[lo];
        }
        /* peaks over the window */
        if (k >= n_settle) {
            double tw = t;
            for (int e = 0; e < ne; e++) {
                double f = force[e];
                if (k == n_settle) peaks[0][e] = f;
                if (f > peaks[1][e]) { peaks[1][e] = f; peaks[2][e] = tw; }
                if (-f > peaks[3][e]) { peaks[3][e] = -f; peaks[4][e] = tw; }
            }
        }
        if (k == n_total) break;
        /* explicit Euler */
        for (int i = 1; i < nn; i++) {
            u[i] += dt * v[i];
            v[i] += dt * acc[i];
        }
    }
}

int main(void)
{
    double dt = read_double();
    long n_settle = read_long(), n_window = read_long(), repeats = read_long();
    nn = (int)read_long();
    if (nn < 2 || nn > MAXN) fail("n_nodes");
    for (int i = 0; i < nn; i++) minv[i] = read_double();
    minv[0] = 0.0; /* the base is driven */
    ne = (int)read_long();
    if (ne < 1 || ne > MAXE) fail("n_elements");
    int off = 0;
    for (int e = 0; e < ne; e++) {
        e_lo[e] = (int)read_long();
        e_up[e] = (int)read_long();
        e_kind[e] = (int)read_long();
        e_c[e] = read_double();
        e_gap[e] = read_double();
        e_n[e] = (int)read_long();
        e_off[e] = off;
        if (e_lo[e] < 0 || e_lo[e] >= nn || e_up[e] < 0 || e_up[e] >= nn) fail("node index");
        if (e_n[e] < 2 || off + e_n[e] > MAXT) fail("table size");
        for (int j = 0; j < e_n[e]; j++) { tx[off + j] = read_double(); ty[off + j] = read_double(); }
        off += e_n[e];
    }
    nk = (int)read_long();
    if (nk < 1 || nk > MAXK) fail("n_knots");
    for (int j = 0; j < nk; j++) { kt[j] = read_double(); ka[j] = read_double(); }
    /* exact velocity and displacement at the knots (piecewise-constant acceleration) */
    kvel[0] = 0.0; kdisp[0] = 0.0;
    for (int j = 1; j < nk; j++) {
        double h = kt[j] - kt[j - 1];
        kvel[j] = kvel[j - 1] + h * ka[j - 1];
        kdisp[j] = kdisp[j - 1] + h * (kvel[j - 1] + h * (0.5 * ka[j - 1]));
    }
    for (int i = 0; i < nn; i++) u_init[i] = read_double();
    for (int i = 0; i < nn; i++) v_init[i] = read_double();

    static double peaks[5][MAXE];
    double best = 1e300;
    for (long r = 0; r < (repeats > 0 ? repeats : 1); r++) {
        double t0 = now();
        run(dt, n_settle, n_window, peaks);
        double t1 = now();
        if (t1 - t0 < best) best = t1 - t0;
    }
    printf("loop_seconds %.9g\n", best);
    printf("steps %ld\n", n_settle + n_window);
    for (int e = 0; e < ne; e++)
        printf("peak %d %.17g %.17g %.17g %.17g %.17g\n", e, peaks[0][e], peaks[1][e], peaks[2][e], peaks[3][e], peaks[4][e]);
    return 0;
}
