/* delcheck._core: the compiled kernels, built by `pip install .` (optional).
 *
 * Exact predicates
 * ----------------
 * orient2d and incircle with the contracts of delcheck.predicates: +1 ccw /
 * inside, -1 cw / outside, 0 collinear / cocircular, and UNDECIDED (2) when
 * this code cannot decide (then the caller uses predicates' Python-integer
 * path). Two stages:
 *
 * 1. The float filter of delcheck.predicates: the same error bounds
 *    (Shewchuk's ccwerrboundA / iccerrboundA) and the same range guard on the
 *    coordinate differences. The constants below mirror predicates.py;
 *    tests/test_core.py asserts that they are equal, bit for bit.
 * 2. For the rows the filter leaves undecided, Shewchuk's expansion
 *    arithmetic (Two_Sum, Two_Diff, Two_Product by a correctly rounded fma,
 *    fast_expansion_sum_zeroelim, scale_expansion_zeroelim, compress), which
 *    evaluates the whole determinant exactly. It is exact only while no
 *    intermediate overflows or falls below 2**-1074, so every node of the
 *    evaluation tree carries bounds (L, H): its components are multiples of
 *    2**L and below 2**H. Multiplying every coordinate by 2**s changes
 *    neither sign (both determinants are homogeneous) and moves a node of
 *    degree n to (L + n*s, H + n*s); the stage uses the feasible s nearest 0,
 *    and answers UNDECIDED when there is none, when a prescaling by 1/4 (for
 *    coordinates at or above 2**1022) would be inexact, or when a coordinate
 *    is not finite.
 *
 * The file must be compiled without floating-point contraction (setup.py
 * passes -ffp-contract=off) and without fast-math: the error-free
 * transformations rely on every operation being rounded on its own.
 *
 * Check kernels
 * -------------
 * The loops of delcheck._fastcheck: the scan of the input, the orientation of
 * every triangle, the pairing of half-edges (a counting sort on the smaller
 * endpoint, then a scan of each vertex's bucket), the in-circle sign of every
 * interior edge, and the Akl-Toussaint hull filter. Each loop releases the
 * GIL, so delcheck._fastcheck can run parts of one step on several threads;
 * the arrays written are the same whatever the split.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(__GNUC__) || defined(__clang__)
#define PREFETCH(p) __builtin_prefetch((const void *)(p), 0, 3)
#else
#define PREFETCH(p) ((void)0)
#endif

/* ------------------------------------------------------------------------ */
/* Constants. The filter's constants mirror delcheck.predicates (one home:
 * there; tests/test_core.py checks these copies against it). */

#define EPS 0x1p-53
static const double CCW_ERRBOUND_A = (3.0 + 16.0 * EPS) * EPS;
static const double ICC_ERRBOUND_A = (10.0 + 96.0 * EPS) * EPS;
static const double ORIENT_LO = 0x1p-500, ORIENT_HI = 0x1p500;
static const double INCIRCLE_LO = 0x1p-250, INCIRCLE_HI = 0x1p250;

/* When every coordinate is 0 or of magnitude within [2**-197, 2**248], every
 * coordinate difference is 0 or within [2**-249, 2**249] (when not 0, a
 * multiple of the smaller operand's ulp): inside both filters' guards, so the
 * *_plain filters skip them. */
static const double PLAIN_LO = 0x1p-197, PLAIN_HI = 0x1p248;

/* Exponent windows of the exact stage: with every non-zero |coordinate| in
 * [2**(TMIN + 52), 2**EMAX), no rescaling is needed. */
#define ORIENT_TMIN (-537)
#define ORIENT_EMAX 500
#define INCIRCLE_TMIN (-268)
#define INCIRCLE_EMAX 250
static const double ORIENT_QUICK_LO = 0x1p-485, ORIENT_QUICK_HI = 0x1p500;       /* 2**(TMIN + 52), 2**EMAX */
static const double INCIRCLE_QUICK_LO = 0x1p-216, INCIRCLE_QUICK_HI = 0x1p250;
static const double HUGE_COORD = 0x1p1022;

#define UNDECIDED 2
#define FILTER_FAIL 3
#define BIG (1 << 20)
#define NO_SHIFT (1 << 30)

/* ------------------------------------------------------------------------ */
/* Error-free transformations */

static inline void two_sum(double a, double b, double *x, double *y)
{
    double s = a + b;
    double bvirt = s - a;
    double avirt = s - bvirt;
    *x = s;
    *y = (a - avirt) + (b - bvirt);
}

static inline void fast_two_sum(double a, double b, double *x, double *y)
{
    /* requires |a| >= |b| (or a == 0) */
    double s = a + b;
    *x = s;
    *y = b - (s - a);
}

static inline void two_diff(double a, double b, double *x, double *y)
{
    double s = a - b;
    double bvirt = a - s;
    double avirt = s + bvirt;
    *x = s;
    *y = (a - avirt) + (bvirt - b);
}

static inline void two_product(double a, double b, double *x, double *y)
{
    double s = a * b;
    *x = s;
    *y = fma(a, b, -s);
}

/* ------------------------------------------------------------------------ */
/* Expansion arithmetic (Shewchuk 1997): components non-overlapping, in
 * increasing magnitude, zeros eliminated, except that zero is the
 * one-component expansion [0]. Outputs never alias inputs. */

static int diff_expansion(double a, double b, double *h)
{
    double x, y;
    two_diff(a, b, &x, &y);
    if (y != 0.0) {
        h[0] = y;
        h[1] = x;
        return 2;
    }
    h[0] = x;
    return 1;
}

static int copy_expansion(const double *e, int elen, double *h)
{
    memcpy(h, e, (size_t)elen * sizeof(double));
    return elen;
}

/* fast_expansion_sum_zeroelim: h = e + f */
static int sum_expansion(const double *e, int elen, const double *f, int flen, double *h)
{
    if (elen == 1 && e[0] == 0.0)
        return copy_expansion(f, flen, h);
    if (flen == 1 && f[0] == 0.0)
        return copy_expansion(e, elen, h);
    int ei = 0, fi = 0, hi = 0;
    double enow = e[0], fnow = f[0], q, hh = 0.0;
    if ((fnow > enow) == (fnow > -enow)) {
        q = enow;
        if (++ei < elen)
            enow = e[ei];
    } else {
        q = fnow;
        if (++fi < flen)
            fnow = f[fi];
    }
    if (ei < elen && fi < flen) {
        if ((fnow > enow) == (fnow > -enow)) {
            fast_two_sum(enow, q, &q, &hh);
            if (++ei < elen)
                enow = e[ei];
        } else {
            fast_two_sum(fnow, q, &q, &hh);
            if (++fi < flen)
                fnow = f[fi];
        }
        if (hh != 0.0)
            h[hi++] = hh;
        while (ei < elen && fi < flen) {
            if ((fnow > enow) == (fnow > -enow)) {
                two_sum(q, enow, &q, &hh);
                if (++ei < elen)
                    enow = e[ei];
            } else {
                two_sum(q, fnow, &q, &hh);
                if (++fi < flen)
                    fnow = f[fi];
            }
            if (hh != 0.0)
                h[hi++] = hh;
        }
    }
    while (ei < elen) {
        two_sum(q, enow, &q, &hh);
        if (++ei < elen)
            enow = e[ei];
        if (hh != 0.0)
            h[hi++] = hh;
    }
    while (fi < flen) {
        two_sum(q, fnow, &q, &hh);
        if (++fi < flen)
            fnow = f[fi];
        if (hh != 0.0)
            h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0)
        h[hi++] = q;
    return hi;
}

/* scale_expansion_zeroelim: h = e * b */
static int scale_expansion(const double *e, int elen, double b, double *h)
{
    double q, hh, p1, p0, s;
    int hi = 0;
    two_product(e[0], b, &q, &hh);
    if (hh != 0.0)
        h[hi++] = hh;
    for (int i = 1; i < elen; i++) {
        two_product(e[i], b, &p1, &p0);
        two_sum(q, p0, &s, &hh);
        if (hh != 0.0)
            h[hi++] = hh;
        fast_two_sum(p1, s, &q, &hh);
        if (hh != 0.0)
            h[hi++] = hh;
    }
    if (q != 0.0 || hi == 0)
        h[hi++] = q;
    return hi;
}

/* Shewchuk's compress, in place */
static int compress_expansion(double *e, int elen)
{
    if (elen <= 1)
        return elen;
    int bottom = elen - 1;
    double q = e[bottom], qnew, small;
    for (int i = elen - 2; i >= 0; i--) {
        fast_two_sum(q, e[i], &qnew, &small);
        if (small != 0.0) {
            e[bottom--] = qnew;
            q = small;
        } else {
            q = qnew;
        }
    }
    int top = 0;
    for (int i = bottom + 1; i < elen; i++) {
        fast_two_sum(e[i], q, &qnew, &small);
        if (small != 0.0)
            e[top++] = small;
        q = qnew;
    }
    e[top] = q;
    return top + 1;
}

/* out = e * f, compressed. Scratch: 2*max(elen, flen) at s, 2*elen*flen at
 * acc; room 2*elen*flen at out. */
static int mul_expansion(const double *e, int elen, const double *f, int flen, double *out, double *s,
                         double *acc)
{
    if (flen > elen) {
        const double *t = e;
        e = f;
        f = t;
        int n = elen;
        elen = flen;
        flen = n;
    }
    if (flen == 1) {
        double b = f[0];
        if (b == 0.0 || (elen == 1 && e[0] == 0.0)) {
            out[0] = 0.0;
            return 1;
        }
        if (elen == 1) {
            double x, y;
            two_product(e[0], b, &x, &y);
            if (y != 0.0) {
                out[0] = y;
                out[1] = x;
                return 2;
            }
            out[0] = x;
            return 1;
        }
        return compress_expansion(out, scale_expansion(e, elen, b, out));
    }
    int n = scale_expansion(e, elen, f[0], out);
    double *cur = out, *other = acc;
    for (int j = 1; j < flen; j++) {
        int ns = scale_expansion(e, elen, f[j], s);
        n = sum_expansion(cur, n, s, ns, other);
        double *t = cur;
        cur = other;
        other = t;
    }
    if (cur != out)
        copy_expansion(cur, n, out);
    return compress_expansion(out, n);
}

static void negate_expansion(double *e, int elen)
{
    for (int i = 0; i < elen; i++)
        e[i] = -e[i];
}

static int sign_of_expansion(const double *e, int elen)
{
    double top = e[elen - 1];
    return top > 0.0 ? 1 : (top < 0.0 ? -1 : 0);
}

/* ------------------------------------------------------------------------ */
/* Exponent bounds (L, H) of the evaluation tree's nodes. A zero node is
 * (BIG, -BIG). Products add bounds (H + 2), sums take min L, max H + 1. */

typedef struct {
    int lo, hi;
} bound_t;

typedef struct {
    int lo, hi;
} window_t;

static int lowbit_exponent(double x)
{
    int e;
    double m = frexp(x, &e);
    int64_t mi = (int64_t)(m * 9007199254740992.0); /* exact: a 53-bit integer mantissa */
    if (mi < 0)
        mi = -mi;
    int t = e - 53;
    while ((mi & 1) == 0) {
        mi >>= 1;
        t++;
    }
    return t;
}

/* all zero; every non-zero |x| in [lo, hi); some |x| >= 2**1022 */
static void magnitudes(const double *xs, int n, double lo, double hi, int *zero, int *inside, int *huge)
{
    *zero = 1;
    *inside = 1;
    *huge = 0;
    for (int i = 0; i < n; i++) {
        if (xs[i] != 0.0) {
            *zero = 0;
            double a = fabs(xs[i]);
            if (a < lo || a >= hi)
                *inside = 0;
            if (a >= HUGE_COORD)
                *huge = 1;
        }
    }
}

static int quarter_exactly(const double *xs, int n)
{
    for (int i = 0; i < n; i++)
        if (xs[i] != 0.0 && lowbit_exponent(xs[i]) < -1072)
            return 0;
    return 1;
}

static int all_finite(const double *xs, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(xs[i]))
            return 0;
    return 1;
}

static bound_t expansion_bounds(const double *e, int n)
{
    bound_t b = {BIG, -BIG};
    if (n == 1 && e[0] == 0.0)
        return b;
    for (int i = 0; i < n; i++)
        if (e[i] != 0.0) {
            int l = lowbit_exponent(e[i]);
            if (l < b.lo)
                b.lo = l;
        }
    frexp(e[n - 1], &b.hi);
    return b;
}

static bound_t pbound(bound_t u, bound_t v)
{
    bound_t r = {BIG, -BIG};
    if (u.lo == BIG || v.lo == BIG)
        return r;
    r.lo = u.lo + v.lo;
    r.hi = u.hi + v.hi + 2;
    return r;
}

static bound_t sbound(bound_t u, bound_t v)
{
    if (u.lo == BIG)
        return v;
    if (v.lo == BIG)
        return u;
    bound_t r = {u.lo < v.lo ? u.lo : v.lo, (u.hi > v.hi ? u.hi : v.hi) + 1};
    return r;
}

static int floordiv(int a, int n) /* n > 0 */
{
    return a >= 0 ? a / n : -((-a + n - 1) / n);
}

/* narrow the feasible shifts by a node of degree n */
static window_t narrow(bound_t node, int n, window_t w)
{
    if (node.lo == BIG)
        return w;
    int lo = -floordiv(1074 + node.lo, n);
    int hi = floordiv(1020 - node.hi, n);
    if (lo > w.lo)
        w.lo = lo;
    if (hi < w.hi)
        w.hi = hi;
    return w;
}

/* the windows of two products u, v and of their sum; returns the sum's bounds */
static bound_t narrow_sum(bound_t u, bound_t v, int n, window_t *w)
{
    *w = narrow(u, n, *w);
    *w = narrow(v, n, *w);
    bound_t total = sbound(u, v);
    *w = narrow(total, n, *w);
    return total;
}

static int pick_shift(window_t w)
{
    if (w.lo > w.hi)
        return NO_SHIFT;
    if (w.lo > 0)
        return w.lo;
    if (w.hi < 0)
        return w.hi;
    return 0;
}

static void ldexp_expansion(double *e, int n, int s)
{
    for (int i = 0; i < n; i++)
        e[i] = ldexp(e[i], s);
}

/* ------------------------------------------------------------------------ */
/* orient2d */

static inline int in_range(double d, double lo, double hi)
{
    double a = fabs(d);
    return d == 0.0 || (a >= lo && a <= hi);
}

static int plain_range_xy(const double *xy, npy_intp n, npy_intp stride)
{
    for (npy_intp i = 0; i < n; i++)
        for (int j = 0; j < 2; j++) {
            double a = fabs(xy[i * stride + j]);
            if (a != 0.0 && !(PLAIN_LO <= a && a <= PLAIN_HI)) /* (false for NaN) */
                return 0;
        }
    return 1;
}

static inline int orient2d_plain(double ax, double ay, double bx, double by, double cx, double cy)
{
    double acx = ax - cx, acy = ay - cy, bcx = bx - cx, bcy = by - cy;
    double detleft = acx * bcy;
    double detright = acy * bcx;
    double det = detleft - detright;
    if (fabs(det) > CCW_ERRBOUND_A * (fabs(detleft) + fabs(detright)))
        return det > 0.0 ? 1 : -1;
    if (detleft == 0.0 && detright == 0.0)
        return 0;
    return FILTER_FAIL;
}

static inline int orient2d_filter(double ax, double ay, double bx, double by, double cx, double cy)
{
    if (in_range(ax - cx, ORIENT_LO, ORIENT_HI) && in_range(ay - cy, ORIENT_LO, ORIENT_HI)
        && in_range(bx - cx, ORIENT_LO, ORIENT_HI) && in_range(by - cy, ORIENT_LO, ORIENT_HI))
        return orient2d_plain(ax, ay, bx, by, cx, cy);
    return FILTER_FAIL;
}

static int orient2d_slow(double ax, double ay, double bx, double by, double cx, double cy)
{
    double xs[6] = {ax, ay, bx, by, cx, cy};
    int zero, quick, huge;
    if (!all_finite(xs, 6))
        return UNDECIDED;
    magnitudes(xs, 6, ORIENT_QUICK_LO, ORIENT_QUICK_HI, &zero, &quick, &huge);
    if (zero)
        return 0;
    if (huge) { /* the differences could overflow: quarter everything first */
        if (!quarter_exactly(xs, 6))
            return UNDECIDED;
        ax *= 0.25;
        ay *= 0.25;
        bx *= 0.25;
        by *= 0.25;
        cx *= 0.25;
        cy *= 0.25;
    }
    double acx[2], acy[2], bcx[2], bcy[2], p[8], q[8], scl[4], acc[8], det[16];
    int nacx = diff_expansion(ax, cx, acx);
    int nacy = diff_expansion(ay, cy, acy);
    int nbcx = diff_expansion(bx, cx, bcx);
    int nbcy = diff_expansion(by, cy, bcy);
    if (!quick) {
        bound_t b_acx = expansion_bounds(acx, nacx), b_acy = expansion_bounds(acy, nacy);
        bound_t b_bcx = expansion_bounds(bcx, nbcx), b_bcy = expansion_bounds(bcy, nbcy);
        window_t w = {-BIG, BIG};
        w = narrow(b_acx, 1, w);
        w = narrow(b_acy, 1, w);
        w = narrow(b_bcx, 1, w);
        w = narrow(b_bcy, 1, w);
        narrow_sum(pbound(b_acx, b_bcy), pbound(b_acy, b_bcx), 2, &w);
        int s = pick_shift(w);
        if (s == NO_SHIFT)
            return UNDECIDED;
        if (s != 0) {
            ldexp_expansion(acx, nacx, s);
            ldexp_expansion(acy, nacy, s);
            ldexp_expansion(bcx, nbcx, s);
            ldexp_expansion(bcy, nbcy, s);
        }
    }
    int np_ = mul_expansion(acx, nacx, bcy, nbcy, p, scl, acc);
    int nq = mul_expansion(acy, nacy, bcx, nbcx, q, scl, acc);
    negate_expansion(q, nq);
    int n = sum_expansion(p, np_, q, nq, det);
    return sign_of_expansion(det, n);
}

static int orient2d_exact_kernel(double ax, double ay, double bx, double by, double cx, double cy)
{
    int r = orient2d_filter(ax, ay, bx, by, cx, cy);
    return r != FILTER_FAIL ? r : orient2d_slow(ax, ay, bx, by, cx, cy);
}

static inline int orient2d_kernel(int plain, double ax, double ay, double bx, double by, double cx, double cy)
{
    int r = plain ? orient2d_plain(ax, ay, bx, by, cx, cy) : orient2d_filter(ax, ay, bx, by, cx, cy);
    return r != FILTER_FAIL ? r : orient2d_slow(ax, ay, bx, by, cx, cy);
}

/* ------------------------------------------------------------------------ */
/* incircle */

static inline int incircle_plain(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                                 double dy)
{
    double adx = ax - dx, ady = ay - dy, bdx = bx - dx, bdy = by - dy, cdx = cx - dx, cdy = cy - dy;
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double alift = adx * adx + ady * ady;
    double blift = bdx * bdx + bdy * bdy;
    double clift = cdx * cdx + cdy * cdy;
    double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
    double permanent = (fabs(bdxcdy) + fabs(cdxbdy)) * alift + (fabs(cdxady) + fabs(adxcdy)) * blift
                       + (fabs(adxbdy) + fabs(bdxady)) * clift;
    if (fabs(det) > ICC_ERRBOUND_A * permanent)
        return det > 0.0 ? 1 : -1;
    return FILTER_FAIL;
}

static inline int incircle_filter(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                                  double dy)
{
    if (in_range(ax - dx, INCIRCLE_LO, INCIRCLE_HI) && in_range(ay - dy, INCIRCLE_LO, INCIRCLE_HI)
        && in_range(bx - dx, INCIRCLE_LO, INCIRCLE_HI) && in_range(by - dy, INCIRCLE_LO, INCIRCLE_HI)
        && in_range(cx - dx, INCIRCLE_LO, INCIRCLE_HI) && in_range(cy - dy, INCIRCLE_LO, INCIRCLE_HI))
        return incircle_plain(ax, ay, bx, by, cx, cy, dx, dy);
    return FILTER_FAIL;
}

/* Scratch of the exact in-circle stage. Worst-case lengths: a difference has
 * <= 2 components, a product of expansions of lengths m and n <= 2*m*n, a
 * sum <= m + n. */
typedef struct {
    double p[8], q[8];                     /* products of differences */
    double alift[16], blift[16], clift[16]; /* lifts */
    double bc[16], ca[16], ab[16];          /* cross terms */
    double scl[32];                         /* a scaled expansion */
    double acc[512];                        /* a product's accumulator */
    double m1[512], m2[512];                /* lift * cross */
    double s1[1024], s2[1536];              /* sums of two and three of them */
} incircle_work_t;

/* out = x*x + y*y, compressed */
static int lift(incircle_work_t *w, const double *x, int nx, const double *y, int ny, double *out)
{
    int np_ = mul_expansion(x, nx, x, nx, w->p, w->scl, w->acc);
    int nq = mul_expansion(y, ny, y, ny, w->q, w->scl, w->acc);
    return compress_expansion(out, sum_expansion(w->p, np_, w->q, nq, out));
}

/* out = ux*vy - vx*uy, compressed */
static int cross(incircle_work_t *w, const double *ux, int nux, const double *vy, int nvy, const double *vx, int nvx,
                 const double *uy, int nuy, double *out)
{
    int np_ = mul_expansion(ux, nux, vy, nvy, w->p, w->scl, w->acc);
    int nq = mul_expansion(vx, nvx, uy, nuy, w->q, w->scl, w->acc);
    negate_expansion(w->q, nq);
    return compress_expansion(out, sum_expansion(w->p, np_, w->q, nq, out));
}

/* the shift making the whole in-circle evaluation tree exact, or NO_SHIFT */
static int incircle_shift(const double *adx, int nadx, const double *ady, int nady, const double *bdx, int nbdx,
                          const double *bdy, int nbdy, const double *cdx, int ncdx, const double *cdy, int ncdy)
{
    bound_t d[6] = {expansion_bounds(adx, nadx), expansion_bounds(ady, nady), expansion_bounds(bdx, nbdx),
                    expansion_bounds(bdy, nbdy), expansion_bounds(cdx, ncdx), expansion_bounds(cdy, ncdy)};
    bound_t bax = d[0], bay = d[1], bbx = d[2], bby = d[3], bcx = d[4], bcy = d[5];
    window_t w = {-BIG, BIG};
    for (int i = 0; i < 6; i++)
        w = narrow(d[i], 1, w);
    bound_t al = narrow_sum(pbound(bax, bax), pbound(bay, bay), 2, &w);
    bound_t bl = narrow_sum(pbound(bbx, bbx), pbound(bby, bby), 2, &w);
    bound_t cl = narrow_sum(pbound(bcx, bcx), pbound(bcy, bcy), 2, &w);
    bound_t bc = narrow_sum(pbound(bbx, bcy), pbound(bcx, bby), 2, &w);
    bound_t ca = narrow_sum(pbound(bcx, bay), pbound(bax, bcy), 2, &w);
    bound_t ab = narrow_sum(pbound(bax, bby), pbound(bbx, bay), 2, &w);
    bound_t m1 = pbound(al, bc), m2 = pbound(bl, ca), m3 = pbound(cl, ab);
    bound_t s1 = narrow_sum(m1, m2, 4, &w);
    narrow_sum(s1, m3, 4, &w);
    return pick_shift(w);
}

static int incircle_slow(double ax, double ay, double bx, double by, double cx, double cy, double dx, double dy)
{
    double xs[8] = {ax, ay, bx, by, cx, cy, dx, dy};
    int zero, quick, huge;
    if (!all_finite(xs, 8))
        return UNDECIDED;
    magnitudes(xs, 8, INCIRCLE_QUICK_LO, INCIRCLE_QUICK_HI, &zero, &quick, &huge);
    if (zero)
        return 0;
    if (huge) { /* the differences could overflow: quarter everything first */
        if (!quarter_exactly(xs, 8))
            return UNDECIDED;
        ax *= 0.25;
        ay *= 0.25;
        bx *= 0.25;
        by *= 0.25;
        cx *= 0.25;
        cy *= 0.25;
        dx *= 0.25;
        dy *= 0.25;
    }
    double adx[2], ady[2], bdx[2], bdy[2], cdx[2], cdy[2];
    int nadx = diff_expansion(ax, dx, adx);
    int nady = diff_expansion(ay, dy, ady);
    int nbdx = diff_expansion(bx, dx, bdx);
    int nbdy = diff_expansion(by, dy, bdy);
    int ncdx = diff_expansion(cx, dx, cdx);
    int ncdy = diff_expansion(cy, dy, cdy);
    if (!quick) {
        int s = incircle_shift(adx, nadx, ady, nady, bdx, nbdx, bdy, nbdy, cdx, ncdx, cdy, ncdy);
        if (s == NO_SHIFT)
            return UNDECIDED;
        if (s != 0) {
            ldexp_expansion(adx, nadx, s);
            ldexp_expansion(ady, nady, s);
            ldexp_expansion(bdx, nbdx, s);
            ldexp_expansion(bdy, nbdy, s);
            ldexp_expansion(cdx, ncdx, s);
            ldexp_expansion(cdy, ncdy, s);
        }
    }
    incircle_work_t w; /* (on the stack: about 34 kB, uninitialised) */
    int nal = lift(&w, adx, nadx, ady, nady, w.alift);
    int nbl = lift(&w, bdx, nbdx, bdy, nbdy, w.blift);
    int ncl = lift(&w, cdx, ncdx, cdy, ncdy, w.clift);
    int nbc = cross(&w, bdx, nbdx, cdy, ncdy, cdx, ncdx, bdy, nbdy, w.bc);
    int nca = cross(&w, cdx, ncdx, ady, nady, adx, nadx, cdy, ncdy, w.ca);
    int nab = cross(&w, adx, nadx, bdy, nbdy, bdx, nbdx, ady, nady, w.ab);
    int n1 = mul_expansion(w.alift, nal, w.bc, nbc, w.m1, w.scl, w.acc);
    int n2 = mul_expansion(w.blift, nbl, w.ca, nca, w.m2, w.scl, w.acc);
    int ns1 = sum_expansion(w.m1, n1, w.m2, n2, w.s1);
    int n3 = mul_expansion(w.clift, ncl, w.ab, nab, w.m1, w.scl, w.acc);
    int ns2 = sum_expansion(w.s1, ns1, w.m1, n3, w.s2);
    return sign_of_expansion(w.s2, ns2);
}

static int incircle_exact_kernel(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                                 double dy)
{
    int r = incircle_filter(ax, ay, bx, by, cx, cy, dx, dy);
    return r != FILTER_FAIL ? r : incircle_slow(ax, ay, bx, by, cx, cy, dx, dy);
}

static inline int incircle_kernel(int plain, double ax, double ay, double bx, double by, double cx, double cy,
                                  double dx, double dy)
{
    int r = plain ? incircle_plain(ax, ay, bx, by, cx, cy, dx, dy)
                  : incircle_filter(ax, ay, bx, by, cx, cy, dx, dy);
    return r != FILTER_FAIL ? r : incircle_slow(ax, ay, bx, by, cx, cy, dx, dy);
}

/* ------------------------------------------------------------------------ */
/* Argument checking: every array is a numpy array of the exact dtype,
 * C-contiguous, of the given number of dimensions (writeable for outputs).
 * The Python wrappers in delcheck._fastcheck and delcheck.predicates make them so. */

static int check_array(PyObject *o, int typenum, int ndim, int writeable, const char *name)
{
    if (!PyArray_Check(o)) {
        PyErr_Format(PyExc_TypeError, "%s must be a numpy array", name);
        return 0;
    }
    PyArrayObject *a = (PyArrayObject *)o;
    if (PyArray_TYPE(a) != typenum || PyArray_NDIM(a) != ndim || !PyArray_IS_C_CONTIGUOUS(a)
        || (writeable && !PyArray_ISWRITEABLE(a))) {
        PyErr_Format(PyExc_TypeError, "%s: expected a C-contiguous%s array of %d dimension(s) and type number %d",
                     name, writeable ? " writeable" : "", ndim, typenum);
        return 0;
    }
    return 1;
}

static int check_points(PyObject *o, const char *name)
{
    if (!check_array(o, NPY_FLOAT64, 2, 0, name))
        return 0;
    if (PyArray_DIM((PyArrayObject *)o, 1) < 2) {
        PyErr_Format(PyExc_ValueError, "%s must have at least two columns", name);
        return 0;
    }
    return 1;
}

#define DATA(o, type) ((type *)PyArray_DATA((PyArrayObject *)(o)))
#define DIM(o, i) PyArray_DIM((PyArrayObject *)(o), (i))

/* ------------------------------------------------------------------------ */
/* Predicates from Python */

static PyObject *py_orient2d(PyObject *self, PyObject *args)
{
    double ax, ay, bx, by, cx, cy;
    if (!PyArg_ParseTuple(args, "dddddd:orient2d", &ax, &ay, &bx, &by, &cx, &cy))
        return NULL;
    return PyLong_FromLong(orient2d_exact_kernel(ax, ay, bx, by, cx, cy));
}

static PyObject *py_incircle(PyObject *self, PyObject *args)
{
    double ax, ay, bx, by, cx, cy, dx, dy;
    if (!PyArg_ParseTuple(args, "dddddddd:incircle", &ax, &ay, &bx, &by, &cx, &cy, &dx, &dy))
        return NULL;
    return PyLong_FromLong(incircle_exact_kernel(ax, ay, bx, by, cx, cy, dx, dy));
}

/* rows(a, b, c[, d], out, stage): kernel results per row into out (int8; may
 * hold UNDECIDED); returns their count. stage 0: filter then exact stage;
 * 1: the exact stage alone (for tests). */
static PyObject *rows_common(PyObject *args, int k, const char *fname)
{
    PyObject *p[4], *out;
    int stage = 0;
    int ok = k == 3 ? PyArg_ParseTuple(args, "OOOO|i", &p[0], &p[1], &p[2], &out, &stage)
                    : PyArg_ParseTuple(args, "OOOOO|i", &p[0], &p[1], &p[2], &p[3], &out, &stage);
    if (!ok)
        return NULL;
    for (int i = 0; i < k; i++)
        if (!check_array(p[i], NPY_FLOAT64, 2, 0, fname))
            return NULL;
    if (!check_array(out, NPY_INT8, 1, 1, fname))
        return NULL;
    npy_intp n = DIM(out, 0);
    for (int i = 0; i < k; i++)
        if (DIM(p[i], 0) != n || DIM(p[i], 1) != 2) {
            PyErr_Format(PyExc_ValueError, "%s: points must be arrays of one shape (k, 2)", fname);
            return NULL;
        }
    const double *a = DATA(p[0], double), *b = DATA(p[1], double), *c = DATA(p[2], double);
    const double *d = k == 4 ? DATA(p[3], double) : NULL;
    int8_t *o = DATA(out, int8_t);
    npy_intp undecided = 0;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp i = 0; i < n; i++) {
        int r;
        const double *ai = a + 2 * i, *bi = b + 2 * i, *ci = c + 2 * i;
        if (k == 3)
            r = stage ? orient2d_slow(ai[0], ai[1], bi[0], bi[1], ci[0], ci[1])
                      : orient2d_exact_kernel(ai[0], ai[1], bi[0], bi[1], ci[0], ci[1]);
        else {
            const double *di = d + 2 * i;
            r = stage ? incircle_slow(ai[0], ai[1], bi[0], bi[1], ci[0], ci[1], di[0], di[1])
                      : incircle_exact_kernel(ai[0], ai[1], bi[0], bi[1], ci[0], ci[1], di[0], di[1]);
        }
        o[i] = (int8_t)r;
        undecided += r == UNDECIDED;
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromSsize_t(undecided);
}

static PyObject *py_orient2d_rows(PyObject *self, PyObject *args)
{
    return rows_common(args, 3, "orient2d_rows");
}

static PyObject *py_incircle_rows(PyObject *self, PyObject *args)
{
    return rows_common(args, 4, "incircle_rows");
}

static PyObject *py_plain_range(PyObject *self, PyObject *args)
{
    PyObject *xy;
    if (!PyArg_ParseTuple(args, "O:plain_range", &xy) || !check_points(xy, "plain_range"))
        return NULL;
    int r;
    Py_BEGIN_ALLOW_THREADS
    r = plain_range_xy(DATA(xy, double), DIM(xy, 0), DIM(xy, 1));
    Py_END_ALLOW_THREADS
    return PyBool_FromLong(r);
}

/* ------------------------------------------------------------------------ */
/* The check's kernels */

/* flags of scan */
#define NONFINITE 1
#define OUT_OF_RANGE 2
#define REPEATED 4
#define PLAIN 8

/* the steps of check_part */
enum { STEP_ORIENT, STEP_COUNT, STEP_ORIENT_COUNT, STEP_OFFSETS, STEP_SCATTER, STEP_MATCH, STEP_INCIRCLE };

/* a vertex with more incident edges sends pairing to the numpy path (the
 * per-vertex matching is quadratic in the vertex degree) */
#define MAX_BUCKET 256
/* a bucket word packs (larger vertex id << 33) | (direction << 32) | half-edge id */
#define LOW32 ((int64_t)0xFFFFFFFF)
#define MAX_PACKED_VERTEX ((1 << 30) - 1)
#define MAX_PACKED_HALFEDGE LOW32

/* how many triangles or half-edges ahead the loops ask for their random reads */
#define AHEAD 32

static inline int64_t next_he(int64_t e)
{
    return e % 3 == 2 ? e - 2 : e + 1;
}

static inline int64_t prev_he(int64_t e)
{
    return e % 3 == 0 ? e + 2 : e - 1;
}

static inline int64_t min64(int64_t a, int64_t b)
{
    return a < b ? a : b;
}

typedef struct {
    const double *xy;
    npy_intp stride; /* columns of the points array */
    npy_intp n;
    const int64_t *tri; /* (m, 3) flat */
    npy_intp m;
    int8_t *orientation;
    int64_t *halfedges;
    npy_intp n_halfedges;
    int8_t *signs;
    int64_t *counts; /* (parts, ncounts) */
    npy_intp ncounts;
    int64_t *bucket;
    int plain;
} check_args_t;

#define X(v) (c->xy[(v) * c->stride])
#define Y(v) (c->xy[(v) * c->stride + 1])

/* 1 if some triangle t0..t1-1 is not strictly counter-clockwise (or undecided) */
static int orient_range(const check_args_t *c, npy_intp t0, npy_intp t1)
{
    int status = 0;
    const int64_t *tri = c->tri;
    for (npy_intp t = t0; t < t1; t++) {
        npy_intp u = t + AHEAD;
        if (u < t1) {
            PREFETCH(&X(tri[3 * u]));
            PREFETCH(&X(tri[3 * u + 1]));
            PREFETCH(&X(tri[3 * u + 2]));
        }
        int64_t a = tri[3 * t], b = tri[3 * t + 1], v = tri[3 * t + 2];
        int r = orient2d_kernel(c->plain, X(a), Y(a), X(b), Y(b), X(v), Y(v));
        c->orientation[t] = (int8_t)r;
        if (r != 1)
            status = 1;
    }
    return status;
}

/* counts[v] = how many half-edges e0..e1-1 have v as their smaller endpoint */
static void count_range(const int64_t *flat, int64_t *counts, npy_intp n, npy_intp e0, npy_intp e1)
{
    memset(counts, 0, (size_t)n * sizeof(int64_t));
    for (npy_intp e = e0; e < e1; e++) {
        npy_intp f = e + 2 * AHEAD;
        if (f < e1)
            PREFETCH(&counts[min64(flat[f], flat[next_he(f)])]);
        counts[min64(flat[e], flat[next_he(e)])] += 1;
    }
}

/* per-part counts (parts, n) to per-part write positions, in place; 2 if a
 * vertex is too busy. Vertex v's bucket holds part 0's half-edges, then part
 * 1's, ...; after the scatter the last part's row holds each bucket's end. */
static int offsets(int64_t *counts, int parts, npy_intp n)
{
    int64_t run = 0;
    for (npy_intp v = 0; v < n; v++) {
        int64_t size = 0;
        for (int k = 0; k < parts; k++)
            size += counts[k * n + v];
        if (size > MAX_BUCKET)
            return 2;
        for (int k = 0; k < parts; k++) {
            int64_t cnt = counts[k * n + v];
            counts[k * n + v] = run;
            run += cnt;
        }
    }
    return 0;
}

/* half-edges e0..e1-1 into their buckets, one packed word each */
static void scatter_range(const int64_t *flat, int64_t *cursor, int64_t *bucket, npy_intp e0, npy_intp e1)
{
    for (npy_intp e = e0; e < e1; e++) {
        /* the cursor two steps ahead, then the bucket slot it points at */
        npy_intp f = e + 2 * AHEAD;
        if (f < e1)
            PREFETCH(&cursor[min64(flat[f], flat[next_he(f)])]);
        f = e + AHEAD;
        if (f < e1)
            PREFETCH(&bucket[cursor[min64(flat[f], flat[next_he(f)])]]);
        int64_t a = flat[e], b = flat[next_he(e)];
        int64_t lo = a < b ? a : b, hi = a < b ? b : a;
        bucket[cursor[lo]] = (hi << 33) | ((int64_t)(a < b) << 32) | (int64_t)e;
        cursor[lo] += 1;
    }
}

/* twins within the buckets of vertices v0..v1-1; 1 when an edge is used three
 * times or twice in one direction (then some entries are left unwritten) */
static int match_range(const int64_t *ends, int64_t *bucket, int64_t *halfedges, npy_intp v0, npy_intp v1)
{
    for (npy_intp v = v0; v < v1; v++) {
        int64_t end = ends[v];
        for (int64_t p = v > 0 ? ends[v - 1] : 0; p < end; p++) {
            int64_t word = bucket[p];
            if (word < 0)
                continue; /* already paired */
            int64_t hi = word >> 33, mate = -1;
            for (int64_t q = p + 1; q < end; q++) {
                int64_t other = bucket[q];
                if (other >> 33 == hi) { /* (a paired word, -1, gives -1) */
                    if (mate != -1 || (((other ^ word) >> 32) & 1) == 0)
                        return 1; /* a third use, or the same direction */
                    mate = q;
                }
            }
            if (mate != -1) {
                int64_t e = word & LOW32, f = bucket[mate] & LOW32;
                halfedges[e] = f;
                halfedges[f] = e;
                bucket[mate] = -1;
            } else {
                halfedges[word & LOW32] = -1; /* every half-edge is written once */
            }
        }
    }
    return 0;
}

static void incircle_range(const check_args_t *c, npy_intp e0, npy_intp e1)
{
    const int64_t *flat = c->tri, *he = c->halfedges;
    for (npy_intp e = e0; e < e1; e++) {
        /* the twin's far vertex two steps ahead, its point and this triangle's one step ahead */
        npy_intp f = e + 4 * AHEAD;
        if (f < e1) {
            int64_t twin = he[f];
            if (twin > f)
                PREFETCH(&flat[prev_he(twin)]);
        }
        f = e + 2 * AHEAD;
        if (f < e1) {
            int64_t twin = he[f];
            if (twin > f)
                PREFETCH(&X(flat[prev_he(twin)]));
            PREFETCH(&X(flat[f]));
        }
        int64_t twin = he[e];
        if (twin <= e) {
            c->signs[e] = -1;
            continue;
        }
        int64_t a = flat[e], b = flat[next_he(e)], v = flat[prev_he(e)], d = flat[prev_he(twin)];
        c->signs[e] = (int8_t)incircle_kernel(c->plain, X(a), Y(a), X(b), Y(b), X(v), Y(v), X(d), Y(d));
    }
}

/* first index i with ends[i] > x (numpy's searchsorted, side="right") */
static npy_intp search_right(const int64_t *ends, npy_intp n, int64_t x)
{
    npy_intp lo = 0, hi = n;
    while (lo < hi) {
        npy_intp mid = lo + (hi - lo) / 2;
        if (ends[mid] <= x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static int check_part(const check_args_t *c, int step, int part, int parts)
{
    npy_intp m = c->m;
    npy_intp t0 = m * part / parts, t1 = m * (part + 1) / parts;
    if (step == STEP_ORIENT || step == STEP_ORIENT_COUNT)
        if (orient_range(c, t0, t1) != 0)
            return 1;
    if (step == STEP_COUNT || step == STEP_ORIENT_COUNT)
        count_range(c->tri, c->counts + part * c->ncounts, c->ncounts, 3 * t0, 3 * t1);
    else if (step == STEP_OFFSETS)
        return offsets(c->counts, parts, c->ncounts);
    else if (step == STEP_SCATTER)
        scatter_range(c->tri, c->counts + part * c->ncounts, c->bucket, 3 * t0, 3 * t1);
    else if (step == STEP_MATCH) {
        const int64_t *ends = c->counts + (parts - 1) * c->ncounts;
        npy_intp n = c->ncounts;
        npy_intp v0 = part == 0 ? 0 : search_right(ends, n, 3 * t0);
        npy_intp v1 = part == parts - 1 ? n : search_right(ends, n, 3 * t1);
        if (match_range(ends, c->bucket, c->halfedges, v0, v1) != 0)
            return 2;
    } else if (step == STEP_INCIRCLE)
        incircle_range(c, 3 * t0, 3 * t1);
    return 0;
}

/* check_part(step, part, parts, points, triangles, orientation, halfedges,
 * signs, counts, bucket, plain): part `part` of `parts` of one step of the
 * check (see delcheck._fastcheck._check_steps). The caller guarantees the
 * sizes each step reads: vertex ids within the points, orientation of
 * length m, halfedges and signs of 3m when read, counts (parts, n) and a
 * bucket of 3m for pairing. */
static PyObject *py_check_part(PyObject *self, PyObject *args)
{
    int step, part, parts, plain;
    PyObject *points, *triangles, *orientation, *halfedges, *signs, *counts, *bucket;
    if (!PyArg_ParseTuple(args, "iiiOOOOOOOp:check_part", &step, &part, &parts, &points, &triangles, &orientation,
                          &halfedges, &signs, &counts, &bucket, &plain))
        return NULL;
    if (!check_points(points, "points") || !check_array(triangles, NPY_INT64, 2, 0, "triangles")
        || !check_array(orientation, NPY_INT8, 1, 1, "orientation")
        || !check_array(halfedges, NPY_INT64, 1, 1, "halfedges") || !check_array(signs, NPY_INT8, 1, 1, "signs")
        || !check_array(counts, NPY_INT64, 2, 1, "counts") || !check_array(bucket, NPY_INT64, 1, 1, "bucket"))
        return NULL;
    npy_intp m = DIM(triangles, 0);
    if (DIM(triangles, 1) != 3 || parts < 1 || part < 0 || part >= parts || step < 0 || step > STEP_INCIRCLE) {
        PyErr_SetString(PyExc_ValueError, "check_part: bad step, part or triangles shape");
        return NULL;
    }
    int orients = step == STEP_ORIENT || step == STEP_ORIENT_COUNT;
    int pairs = step >= STEP_COUNT && step <= STEP_MATCH;
    if ((orients && DIM(orientation, 0) < m) || ((pairs || step == STEP_INCIRCLE) && DIM(halfedges, 0) < 3 * m)
        || (step == STEP_INCIRCLE && DIM(signs, 0) < 3 * m)
        || (pairs && (DIM(counts, 0) != parts || DIM(counts, 1) != DIM(points, 0) || DIM(bucket, 0) < 3 * m))) {
        PyErr_SetString(PyExc_ValueError, "check_part: arrays too short for this step");
        return NULL;
    }
    check_args_t c = {DATA(points, double), DIM(points, 1), DIM(points, 0), DATA(triangles, int64_t), m,
                      DATA(orientation, int8_t), DATA(halfedges, int64_t), DIM(halfedges, 0), DATA(signs, int8_t),
                      DATA(counts, int64_t), DIM(counts, 1), DATA(bucket, int64_t), plain};
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = check_part(&c, step, part, parts);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(status);
}

/* scan(points, source, triangles, used, copy) -> flags: the pass of
 * delcheck._fastcheck.scan_arrays */
static PyObject *py_scan(PyObject *self, PyObject *args)
{
    PyObject *points, *source, *triangles, *used;
    int copy;
    if (!PyArg_ParseTuple(args, "OOOOp:scan", &points, &source, &triangles, &used, &copy))
        return NULL;
    if (!check_array(points, NPY_FLOAT64, 2, 0, "points") || !check_array(source, NPY_INT64, 2, 0, "source")
        || !check_array(triangles, NPY_INT64, 2, copy, "triangles") || !check_array(used, NPY_BOOL, 1, 1, "used"))
        return NULL;
    npy_intp n = DIM(points, 0), k = DIM(points, 1), m = DIM(source, 0);
    if (DIM(source, 1) != 3 || DIM(used, 0) != n || (copy && (DIM(triangles, 0) != m || DIM(triangles, 1) != 3))) {
        PyErr_SetString(PyExc_ValueError, "scan: shapes do not match");
        return NULL;
    }
    const double *xy = DATA(points, double);
    const int64_t *src = DATA(source, int64_t);
    int64_t *dst = DATA(triangles, int64_t);
    npy_bool *u = DATA(used, npy_bool);
    long status = 0;
    Py_BEGIN_ALLOW_THREADS
    int plain = 1;
    for (npy_intp i = 0; i < n && status == 0; i++)
        for (npy_intp j = 0; j < k; j++) {
            double x = xy[i * k + j];
            if (!isfinite(x)) {
                status = NONFINITE;
                plain = 0;
                break;
            }
            double a = fabs(x);
            if (j < 2 && a != 0.0 && !(PLAIN_LO <= a && a <= PLAIN_HI)) /* as plain_range */
                plain = 0;
        }
    if (plain)
        status |= PLAIN;
    for (npy_intp t = 0; t < m; t++) {
        int64_t a = src[3 * t], b = src[3 * t + 1], v = src[3 * t + 2];
        if (copy) {
            dst[3 * t] = a;
            dst[3 * t + 1] = b;
            dst[3 * t + 2] = v;
        }
        if (a < 0 || a >= n || b < 0 || b >= n || v < 0 || v >= n) {
            status |= OUT_OF_RANGE;
            continue;
        }
        if (a == b || b == v || a == v)
            status |= REPEATED;
        u[a] = 1;
        u[b] = 1;
        u[v] = 1;
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(status);
}

/* ------------------------------------------------------------------------ */
/* The convex hull's Akl-Toussaint filter */

/* out[p] = 1 if point p is not strictly left of every edge of the ccw
 * convex polygon, 0 if it is, UNDECIDED if an orientation was */
static void not_strictly_inside(const double *xy, npy_intp n, npy_intp st, const int64_t *polygon, npy_intp k,
                                int8_t *out)
{
    int plain = plain_range_xy(xy, n, st);
    for (npy_intp p = 0; p < n; p++) {
        double x = xy[st * p], y = xy[st * p + 1];
        int8_t result = 0; /* strictly inside until an edge says otherwise */
        for (npy_intp i = 0; i < k; i++) {
            int64_t a = polygon[i], b = polygon[i + 1 < k ? i + 1 : 0];
            int s = orient2d_kernel(plain, xy[st * a], xy[st * a + 1], xy[st * b], xy[st * b + 1], x, y);
            if (s == UNDECIDED) {
                result = UNDECIDED;
                break;
            }
            if (s <= 0) {
                result = 1;
                break;
            }
        }
        out[p] = result;
    }
}

static int lex_less(const double *xy, npy_intp st, int64_t i, int64_t j)
{
    return xy[st * i] < xy[st * j] || (xy[st * i] == xy[st * j] && xy[st * i + 1] < xy[st * j + 1]);
}

#define MAX_DIRECTIONS 64

/* hull_candidates(points, cos, sin, outside) -> int: mark the points that may
 * be hull corners. The filter polygon is the exact hull (monotone chain) of
 * the points extreme in the given directions (found in float: any point will
 * do). Returns -1 when an orientation was undecided there, else the polygon
 * size. */
static PyObject *py_hull_candidates(PyObject *self, PyObject *args)
{
    PyObject *points, *cosines, *sines, *outside;
    if (!PyArg_ParseTuple(args, "OOOO:hull_candidates", &points, &cosines, &sines, &outside))
        return NULL;
    if (!check_points(points, "points") || !check_array(cosines, NPY_FLOAT64, 1, 0, "cos")
        || !check_array(sines, NPY_FLOAT64, 1, 0, "sin") || !check_array(outside, NPY_INT8, 1, 1, "outside"))
        return NULL;
    npy_intp n = DIM(points, 0), k = DIM(cosines, 0), st = DIM(points, 1);
    if (DIM(sines, 0) != k || DIM(outside, 0) != n || k > MAX_DIRECTIONS || k < 1 || n < 1) {
        PyErr_SetString(PyExc_ValueError, "hull_candidates: bad shapes");
        return NULL;
    }
    const double *xy = DATA(points, double), *cs = DATA(cosines, double), *sn = DATA(sines, double);
    int8_t *out = DATA(outside, int8_t);
    long h = 0;
    Py_BEGIN_ALLOW_THREADS
    double best[MAX_DIRECTIONS];
    int64_t extreme[MAX_DIRECTIONS], ids[MAX_DIRECTIONS], hull[2 * MAX_DIRECTIONS + 1];
    for (npy_intp d = 0; d < k; d++) {
        best[d] = -INFINITY;
        extreme[d] = 0;
    }
    for (npy_intp p = 0; p < n; p++) {
        double x = xy[st * p], y = xy[st * p + 1];
        for (npy_intp d = 0; d < k; d++) {
            double v = x * cs[d] + y * sn[d];
            if (v > best[d]) {
                best[d] = v;
                extreme[d] = p;
            }
        }
    }
    /* the distinct extreme ids, sorted (numpy's unique), then in lexicographic order */
    npy_intp nids = 0;
    for (npy_intp d = 0; d < k; d++) {
        int64_t v = extreme[d];
        npy_intp i = 0;
        while (i < nids && ids[i] < v)
            i++;
        if (i < nids && ids[i] == v)
            continue;
        memmove(ids + i + 1, ids + i, (size_t)(nids - i) * sizeof(int64_t));
        ids[i] = v;
        nids++;
    }
    for (npy_intp i = 1; i < nids; i++)
        for (npy_intp j = i; j > 0 && lex_less(xy, st, ids[j], ids[j - 1]); j--) {
            int64_t t = ids[j];
            ids[j] = ids[j - 1];
            ids[j - 1] = t;
        }
    int failed = 0;
    for (int rev = 0; rev < 2 && !failed; rev++) {
        long base = h;
        for (npy_intp i = 0; i < nids && !failed; i++) {
            int64_t v = rev == 0 ? ids[i] : ids[nids - 1 - i];
            while (h - base >= 2) {
                int64_t a = hull[h - 2], b = hull[h - 1];
                int s = orient2d_exact_kernel(xy[st * a], xy[st * a + 1], xy[st * b], xy[st * b + 1], xy[st * v],
                                              xy[st * v + 1]);
                if (s == UNDECIDED) {
                    failed = 1;
                    break;
                }
                if (s > 0)
                    break;
                h--;
            }
            hull[h++] = v;
        }
        h--; /* the chain's last point starts the other chain */
    }
    if (failed)
        h = -1;
    else if (h < 3)
        memset(out, 1, (size_t)n);
    else
        not_strictly_inside(xy, n, st, hull, h, out);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(h);
}


/* ------------------------------------------------------------------------ */
/* The readers' loops (delcheck.formats) */

/* parse_floats(text, out): the whitespace-separated tokens of the bytes text
 * (separators: space, tab, CR, LF), each parsed by PyOS_string_to_double, the
 * function float() and numpy's text parser call, so every value is
 * float(token) bit for bit. Returns how many were written to the float64
 * array out, or -1 when a token does not parse whole or out is too short. */
static PyObject *py_parse_floats(PyObject *self, PyObject *args)
{
    const char *s;
    Py_ssize_t n;
    PyObject *out;
    if (!PyArg_ParseTuple(args, "y#O:parse_floats", &s, &n, &out))
        return NULL;
    if (!check_array(out, NPY_FLOAT64, 1, 1, "out"))
        return NULL;
    double *o = DATA(out, double);
    npy_intp cap = DIM(out, 0), k = 0;
    Py_ssize_t i = 0;
    for (;;) {
        while (i < n && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n'))
            i++;
        if (i >= n)
            break;
        Py_ssize_t j = i;
        while (j < n && s[j] != ' ' && s[j] != '\t' && s[j] != '\r' && s[j] != '\n' && s[j] != '\0')
            j++;
        if (k >= cap || (j < n && s[j] == '\0'))
            return PyLong_FromLong(-1);
        char *end = NULL;
        double v = PyOS_string_to_double(s + i, &end, NULL);
        if (end != s + j) {
            PyErr_Clear();
            return PyLong_FromLong(-1);
        }
        o[k++] = v;
        i = j;
    }
    return PyLong_FromSsize_t(k);
}

/* count_tokens(a, starts, out): out[i] = how many tokens (runs of bytes > 32)
 * begin in segment i of the buffer a (segment i: starts[i] .. starts[i+1]) */
static PyObject *py_count_tokens(PyObject *self, PyObject *args)
{
    PyObject *buf, *starts, *out;
    if (!PyArg_ParseTuple(args, "OOO:count_tokens", &buf, &starts, &out))
        return NULL;
    if (!check_array(buf, NPY_UINT8, 1, 0, "a") || !check_array(starts, NPY_INT64, 1, 0, "starts")
        || !check_array(out, NPY_INT64, 1, 1, "out"))
        return NULL;
    npy_intp size = DIM(buf, 0), k = DIM(starts, 0);
    if (DIM(out, 0) != k) {
        PyErr_SetString(PyExc_ValueError, "count_tokens: out must have one entry per segment");
        return NULL;
    }
    const uint8_t *a = DATA(buf, uint8_t);
    const int64_t *st = DATA(starts, int64_t);
    int64_t *o = DATA(out, int64_t);
    for (npy_intp i = 0; i < k; i++) {
        int64_t lo = st[i], hi = i + 1 < k ? st[i + 1] : size;
        if (lo < 0 || hi > size || lo > hi) {
            PyErr_SetString(PyExc_ValueError, "count_tokens: segment starts must increase within the buffer");
            return NULL;
        }
    }
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp i = 0; i < k; i++) {
        int64_t lo = st[i], hi = i + 1 < k ? st[i + 1] : size, c = 0;
        int inside = lo > 0 && a[lo - 1] > 32; /* a token that began before the segment */
        for (int64_t p = lo; p < hi; p++) {
            int word = a[p] > 32;
            if (word && !inside)
                c++;
            inside = word;
        }
        o[i] = c;
    }
    Py_END_ALLOW_THREADS
    return Py_BuildValue("");
}

/* ply_walk(buf, at, n, cs, big, isz, offsets, counts) -> rows: row offsets and
 * counts of n variable-length binary PLY lists from byte at (count of cs
 * bytes, big- or little-endian, then count items of isz bytes); returns the
 * number of complete rows */
static PyObject *py_ply_walk(PyObject *self, PyObject *args)
{
    PyObject *buf, *offsets, *counts;
    Py_ssize_t at, n, cs, isz;
    int big;
    if (!PyArg_ParseTuple(args, "OnnnpnOO:ply_walk", &buf, &at, &n, &cs, &big, &isz, &offsets, &counts))
        return NULL;
    if (!check_array(buf, NPY_UINT8, 1, 0, "buf") || !check_array(offsets, NPY_INT64, 1, 1, "offsets")
        || !check_array(counts, NPY_INT64, 1, 1, "counts"))
        return NULL;
    if (DIM(offsets, 0) < n || DIM(counts, 0) < n || at < 0 || cs < 1 || cs > 8 || isz < 0) {
        PyErr_SetString(PyExc_ValueError, "ply_walk: bad arguments");
        return NULL;
    }
    const uint8_t *b = DATA(buf, uint8_t);
    int64_t size = DIM(buf, 0), pos = at, *off = DATA(offsets, int64_t), *cnt = DATA(counts, int64_t);
    Py_ssize_t i;
    Py_BEGIN_ALLOW_THREADS
    for (i = 0; i < n; i++) {
        if (pos + cs > size)
            break;
        int64_t c = 0;
        int over = 0;
        for (Py_ssize_t k = 0; k < cs; k++) {
            c = c * 256 + (big ? b[pos + k] : b[pos + cs - 1 - k]);
            if (c > size) {
                over = 1;
                break;
            }
        }
        if (over)
            break;
        int64_t end = pos + cs + c * isz;
        if (end > size)
            break;
        off[i] = pos;
        cnt[i] = c;
        pos = end;
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromSsize_t(i);
}

/* ------------------------------------------------------------------------ */
/* Repair kernels: the ports of delcheck._repair_kernels used by a flips-only
 * repair (edge_flags, lawson_region, seed_deferred, lawson, flip_stats,
 * check_flipped), statement for statement, with the same predicates as the
 * check (the filter, then the exact stage). Every loop releases the GIL
 * (lawson_region runs in several threads at once, on disjoint slots). */

/* ctl slots of lawson; the same values as delcheck._repair_kernels (tests/test_core_repair.py) */
enum { CTL_SP, CTL_FLIPS, CTL_NREMOVED, CTL_SEED, CTL_M3, CTL_LIMIT, CTL_SP0, CTL_STATUS, CTL_LOWWATER, CTL_PROBE,
       CTL_TRACK, CTL_SIZE };
enum { SEED_NONE, SEED_ALL, SEED_SIGNS };
enum { LAWSON_DONE, LAWSON_OVER_LIMIT };
enum { CHECK_OK, CHECK_WRONG, CHECK_UNSURE };

#define RX(v) (xy[(v) * st])
#define RY(v) (xy[(v) * st + 1])

typedef struct {
    int64_t *T, *H, *stack;
    uint8_t *fixed, *made, *instack;
    int64_t *removed;
    int64_t n;
    int track;
} flips_t;

/* push half-edge e unless it is a boundary/fixed edge or already queued */
static inline npy_intp push_edge(const flips_t *f, npy_intp sp, int64_t e)
{
    int64_t t = f->H[e];
    if (t < 0 || f->fixed[e] != 0)
        return sp;
    if (f->instack[e] != 0 || f->instack[t] != 0)
        return sp;
    f->instack[e] = 1;
    f->stack[sp] = e;
    return sp + 1;
}

/* flip the interior edge e, push the four outer edges of its quad (see _repair_kernels._flip) */
static npy_intp flip_edge(const flips_t *f, npy_intp sp, int64_t e, int64_t *nrem)
{
    int64_t *T = f->T, *H = f->H;
    uint8_t *fixed = f->fixed, *made = f->made;
    int64_t tw = H[e], al = next_he(e), ar = prev_he(e), br = next_he(tw), bl = prev_he(tw);
    if (f->track && made[e] == 0) {
        int64_t a = T[e], b = T[al];
        f->removed[(*nrem)++] = (a < b ? a : b) * f->n + (a < b ? b : a);
    }
    int64_t p0 = T[ar], p1 = T[bl];
    T[e] = p1;
    T[tw] = p0;
    int64_t hbl = H[bl], har = H[ar];
    H[e] = hbl;
    if (hbl >= 0)
        H[hbl] = e;
    H[tw] = har;
    if (har >= 0)
        H[har] = tw;
    fixed[e] = fixed[bl];
    fixed[tw] = fixed[ar];
    made[e] = made[bl];
    made[tw] = made[ar];
    H[ar] = bl;
    H[bl] = ar;
    fixed[ar] = 0;
    fixed[bl] = 0;
    made[ar] = 1;
    made[bl] = 1;
    sp = push_edge(f, sp, e);
    sp = push_edge(f, sp, al);
    sp = push_edge(f, sp, tw);
    sp = push_edge(f, sp, br);
    return sp;
}

/* The arrays common to lawson and lawson_region, checked: T, H, fixed, made, xy, stack, instack. */
static int flip_arrays(PyObject *T, PyObject *H, PyObject *fixed, PyObject *made, PyObject *xy, PyObject *stack,
                       PyObject *instack, PyObject *removed, npy_intp *m3)
{
    if (!check_array(T, NPY_INT64, 1, 1, "T") || !check_array(H, NPY_INT64, 1, 1, "H")
        || !check_array(fixed, NPY_UINT8, 1, 1, "fixed") || !check_array(made, NPY_UINT8, 1, 1, "made")
        || !check_points(xy, "xy") || !check_array(stack, NPY_INT64, 1, 1, "stack")
        || !check_array(instack, NPY_UINT8, 1, 1, "instack") || !check_array(removed, NPY_INT64, 1, 1, "removed"))
        return 0;
    npy_intp n3 = DIM(T, 0);
    if (DIM(H, 0) < n3 || DIM(fixed, 0) < n3 || DIM(made, 0) < n3 || DIM(stack, 0) < n3 || DIM(instack, 0) < n3) {
        PyErr_SetString(PyExc_ValueError, "the working arrays must be as long as T");
        return 0;
    }
    *m3 = n3;
    return 1;
}

/* lawson(T, H, fixed, made, xy, stack, instack, ctl, signs, removed, res_e, res_quad, res_sign, pend_e,
 * pend_quad) -> number of pending edges (see delcheck._repair_kernels.lawson) */
static PyObject *py_lawson(PyObject *self, PyObject *args)
{
    PyObject *T, *H, *fixed, *made, *xy, *stack, *instack, *ctl_o, *signs_o, *removed, *res_e_o, *res_quad_o,
        *res_sign_o, *pend_e_o, *pend_quad_o;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOOOOOO:lawson", &T, &H, &fixed, &made, &xy, &stack, &instack, &ctl_o,
                          &signs_o, &removed, &res_e_o, &res_quad_o, &res_sign_o, &pend_e_o, &pend_quad_o))
        return NULL;
    npy_intp n3;
    if (!flip_arrays(T, H, fixed, made, xy, stack, instack, removed, &n3) || !check_array(ctl_o, NPY_INT64, 1, 1, "ctl")
        || !check_array(signs_o, NPY_INT8, 1, 0, "signs") || !check_array(res_e_o, NPY_INT64, 1, 0, "res_e")
        || !check_array(res_quad_o, NPY_INT64, 2, 0, "res_quad") || !check_array(res_sign_o, NPY_INT8, 1, 0, "res_sign")
        || !check_array(pend_e_o, NPY_INT64, 1, 1, "pend_e") || !check_array(pend_quad_o, NPY_INT64, 2, 1, "pend_quad"))
        return NULL;
    int64_t *ctl = DATA(ctl_o, int64_t);
    npy_intp nres = DIM(res_e_o, 0), cap = DIM(pend_e_o, 0);
    if (DIM(ctl_o, 0) < CTL_SIZE || ctl[CTL_M3] > n3 || ctl[CTL_M3] < 0
        || (ctl[CTL_SEED] == SEED_SIGNS && DIM(signs_o, 0) < ctl[CTL_M3]) || DIM(res_quad_o, 0) != nres
        || (nres && DIM(res_quad_o, 1) != 4) || DIM(res_sign_o, 0) != nres || DIM(pend_quad_o, 0) < cap
        || DIM(pend_quad_o, 1) != 4) {
        PyErr_SetString(PyExc_ValueError, "lawson: ctl or the pending arrays have the wrong shape");
        return NULL;
    }
    flips_t f = {DATA(T, int64_t), DATA(H, int64_t), DATA(stack, int64_t), DATA(fixed, uint8_t),
                 DATA(made, uint8_t), DATA(instack, uint8_t), DATA(removed, int64_t), DIM(xy, 0),
                 ctl[CTL_TRACK] != 0};
    const double *xy_ = DATA(xy, double);
    npy_intp st = DIM(xy, 1);
    const int8_t *signs = DATA(signs_o, int8_t);
    const int64_t *res_e = DATA(res_e_o, int64_t), *res_quad = DATA(res_quad_o, int64_t);
    const int8_t *res_sign = DATA(res_sign_o, int8_t);
    int64_t *pend_e = DATA(pend_e_o, int64_t), *pend_quad = DATA(pend_quad_o, int64_t);
    npy_intp npend = 0;
    Py_BEGIN_ALLOW_THREADS
    const double *xy = xy_;
    int64_t *T_ = f.T, *H_ = f.H, *stk = f.stack;
    uint8_t *fx = f.fixed, *ins = f.instack;
    npy_intp sp = ctl[CTL_SP];
    int64_t flips = ctl[CTL_FLIPS], nrem = ctl[CTL_NREMOVED];
    if (ctl[CTL_SEED] != SEED_NONE) {
        int64_t mode = ctl[CTL_SEED];
        ctl[CTL_SEED] = SEED_NONE;
        sp = 0;
        for (int64_t e = 0; e < ctl[CTL_M3]; e++) {
            int64_t t = H_[e];
            if (t > e && fx[e] == 0 && fx[t] == 0
                && (mode == SEED_ALL || signs[e] == 1 || signs[e] == UNDECIDED)) {
                stk[sp++] = e;
                ins[e] = 1;
            } else if (ins[e] != 0)
                ins[e] = 0;
        }
        ctl[CTL_SP0] = sp;
        ctl[CTL_LOWWATER] = sp;
        ctl[CTL_PROBE] = sp / 100 > 1000 ? sp / 100 : 1000;
    }
    for (npy_intp k = 0; k < nres; k++) {
        int64_t e = res_e[k], tw = H_[e];
        if (tw < 0 || fx[e] != 0)
            continue;
        const int64_t *qd = res_quad + 4 * k;
        if (T_[e] != qd[0] || T_[next_he(e)] != qd[1] || T_[prev_he(e)] != qd[2] || T_[prev_he(tw)] != qd[3]) {
            sp = push_edge(&f, sp, e);
            continue;
        }
        if (res_sign[k] > 0) {
            sp = flip_edge(&f, sp, e, &nrem);
            flips++;
        }
    }
    int64_t limit = ctl[CTL_LIMIT], sp0 = ctl[CTL_SP0], lowwater = ctl[CTL_LOWWATER], probe = ctl[CTL_PROBE];
    int64_t status = LAWSON_DONE;
    while (sp > 0 && npend < cap) {
        /* bound by memory latency (vertex ids in no spatial order): fetch, in
         * stages, what the edges a few places down the stack will need */
        if (sp > 16) {
            int64_t g = stk[sp - 17];
            PREFETCH(T_ + g);
            PREFETCH(H_ + g);
        }
        if (sp > 8) {
            int64_t g = stk[sp - 9];
            PREFETCH(xy + T_[g] * st);
            PREFETCH(xy + T_[next_he(g)] * st);
            PREFETCH(xy + T_[prev_he(g)] * st);
            int64_t h = H_[g];
            if (h >= 0)
                PREFETCH(T_ + prev_he(h));
        }
        if (sp > 4) {
            int64_t h = H_[stk[sp - 5]];
            if (h >= 0)
                PREFETCH(xy + T_[prev_he(h)] * st);
        }
        if (limit >= 0) {
            if (flips > limit) {
                status = LAWSON_OVER_LIMIT;
                break;
            }
            if (sp < lowwater) {
                lowwater = sp;
                if (probe > 0 && sp0 - lowwater >= probe) {
                    probe = 0;
                    if (flips * sp0 > limit * (sp0 - lowwater)) {
                        status = LAWSON_OVER_LIMIT;
                        break;
                    }
                }
            }
        }
        int64_t e = stk[--sp];
        ins[e] = 0;
        int64_t tw = H_[e];
        if (tw < 0 || fx[e] != 0)
            continue;
        int64_t a = T_[e], b = T_[next_he(e)], c = T_[prev_he(e)], d = T_[prev_he(tw)];
        int s = incircle_exact_kernel(RX(c), RY(c), RX(a), RY(a), RX(b), RY(b), RX(d), RY(d));
        if (s == UNDECIDED) {
            pend_e[npend] = e;
            pend_quad[4 * npend] = a;
            pend_quad[4 * npend + 1] = b;
            pend_quad[4 * npend + 2] = c;
            pend_quad[4 * npend + 3] = d;
            npend++;
        } else if (s > 0) {
            sp = flip_edge(&f, sp, e, &nrem);
            flips++;
        }
    }
    ctl[CTL_SP] = sp;
    ctl[CTL_FLIPS] = flips;
    ctl[CTL_NREMOVED] = nrem;
    ctl[CTL_STATUS] = status;
    ctl[CTL_LOWWATER] = lowwater;
    ctl[CTL_PROBE] = probe;
    Py_END_ALLOW_THREADS
    return PyLong_FromSsize_t(npend);
}

/* h is a boundary half-edge (-1) or among e0..e1-1 */
static inline int inside_range(int64_t h, int64_t e0, int64_t e1)
{
    return h < 0 || (e0 <= h && h < e1);
}

/* lawson_region(T, H, fixed, made, xy, stack, instack, signs, removed, deferred, lo, hi, track, limit, out)
 * (see delcheck._repair_kernels.lawson_region) */
static PyObject *py_lawson_region(PyObject *self, PyObject *args)
{
    PyObject *T, *H, *fixed, *made, *xy, *stack, *instack, *signs_o, *removed, *deferred_o, *out_o;
    Py_ssize_t lo, hi;
    int track;
    long long limit;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOnniLO:lawson_region", &T, &H, &fixed, &made, &xy, &stack, &instack,
                          &signs_o, &removed, &deferred_o, &lo, &hi, &track, &limit, &out_o))
        return NULL;
    npy_intp n3;
    if (!flip_arrays(T, H, fixed, made, xy, stack, instack, removed, &n3)
        || !check_array(signs_o, NPY_INT8, 1, 0, "signs") || !check_array(deferred_o, NPY_INT64, 1, 1, "deferred")
        || !check_array(out_o, NPY_INT64, 1, 1, "out"))
        return NULL;
    if (lo < 0 || hi < lo || 3 * hi > n3 || DIM(signs_o, 0) < 3 * hi || DIM(deferred_o, 0) < 3 * hi
        || DIM(out_o, 0) < 4 || (track && DIM(removed, 0) < 3 * (hi - lo))) {
        PyErr_SetString(PyExc_ValueError, "lawson_region: bad range or arrays too short");
        return NULL;
    }
    flips_t f = {DATA(T, int64_t), DATA(H, int64_t), DATA(stack, int64_t), DATA(fixed, uint8_t),
                 DATA(made, uint8_t), DATA(instack, uint8_t), DATA(removed, int64_t), DIM(xy, 0), track != 0};
    const double *xy_ = DATA(xy, double);
    npy_intp st = DIM(xy, 1);
    const int8_t *signs = DATA(signs_o, int8_t);
    int64_t *deferred = DATA(deferred_o, int64_t), *out = DATA(out_o, int64_t);
    Py_BEGIN_ALLOW_THREADS
    const double *xy = xy_;
    int64_t *T_ = f.T, *H_ = f.H, *stk = f.stack;
    uint8_t *fx = f.fixed, *ins = f.instack;
    int64_t e0 = 3 * (int64_t)lo, e1 = 3 * (int64_t)hi;
    int64_t sp = e0, nd = e0;
    for (int64_t e = e0; e < e1; e++) {
        if (ins[e] != 0)
            ins[e] = 0;
        int64_t t = H_[e];
        if (t > e && fx[e] == 0 && (signs[e] == 1 || signs[e] == UNDECIDED)) {
            if (t >= e1) { /* (its fixed flag is another part's) */
                ins[e] = 2;
                deferred[nd++] = e;
            } else if (fx[t] == 0) {
                ins[e] = 1;
                stk[sp++] = e;
            }
        }
    }
    int64_t sp0 = sp - e0, lowwater = sp, probe = sp0 / 100 > 1000 ? sp0 / 100 : 1000;
    int64_t flips = 0, nrem = 0, status = LAWSON_DONE;
    while (sp > e0) {
        if (sp - e0 > 16) {
            int64_t g = stk[sp - 17];
            PREFETCH(T_ + g);
            PREFETCH(H_ + g);
        }
        if (sp - e0 > 8) {
            int64_t g = stk[sp - 9];
            PREFETCH(xy + T_[g] * st);
            PREFETCH(xy + T_[next_he(g)] * st);
            PREFETCH(xy + T_[prev_he(g)] * st);
            int64_t h = H_[g];
            if (e0 <= h && h < e1)
                PREFETCH(T_ + prev_he(h));
        }
        if (limit >= 0) {
            if (flips > limit) {
                status = LAWSON_OVER_LIMIT;
                break;
            }
            if (sp < lowwater) {
                lowwater = sp;
                if (probe > 0 && sp0 - (lowwater - e0) >= probe) {
                    probe = 0;
                    if (flips * sp0 > (int64_t)limit * (sp0 - (lowwater - e0))) {
                        status = LAWSON_OVER_LIMIT;
                        break;
                    }
                }
            }
        }
        int64_t e = stk[--sp];
        ins[e] = 0;
        int64_t tw = H_[e];
        if (tw < 0 || fx[e] != 0)
            continue;
        if (!(e0 <= tw && tw < e1)) {
            ins[e] = 2;
            deferred[nd++] = e;
            continue;
        }
        int64_t a = T_[e], b = T_[next_he(e)], c = T_[prev_he(e)], d = T_[prev_he(tw)];
        int s = incircle_exact_kernel(RX(c), RY(c), RX(a), RY(a), RX(b), RY(b), RX(d), RY(d));
        if (s != UNDECIDED && s <= 0)
            continue;
        if (s == UNDECIDED || !inside_range(H_[next_he(e)], e0, e1) || !inside_range(H_[prev_he(e)], e0, e1)
            || !inside_range(H_[next_he(tw)], e0, e1) || !inside_range(H_[prev_he(tw)], e0, e1)) {
            ins[e] = 2;
            deferred[nd++] = e;
            continue;
        }
        sp = flip_edge(&f, sp, e, &nrem);
        flips++;
    }
    while (sp > e0) { /* stopped early: the rest goes to the caller */
        int64_t e = stk[--sp];
        ins[e] = 2;
        deferred[nd++] = e;
    }
    out[0] = flips;
    out[1] = nd;
    out[2] = nrem;
    out[3] = status;
    Py_END_ALLOW_THREADS
    Py_RETURN_NONE;
}

/* seed_deferred(stack, instack, ctl, deferred, bounds) (see delcheck._repair_kernels.seed_deferred) */
static PyObject *py_seed_deferred(PyObject *self, PyObject *args)
{
    PyObject *stack_o, *instack_o, *ctl_o, *deferred_o, *bounds_o;
    if (!PyArg_ParseTuple(args, "OOOOO:seed_deferred", &stack_o, &instack_o, &ctl_o, &deferred_o, &bounds_o))
        return NULL;
    if (!check_array(stack_o, NPY_INT64, 1, 1, "stack") || !check_array(instack_o, NPY_UINT8, 1, 1, "instack")
        || !check_array(ctl_o, NPY_INT64, 1, 1, "ctl") || !check_array(deferred_o, NPY_INT64, 1, 0, "deferred")
        || !check_array(bounds_o, NPY_INT64, 2, 0, "bounds"))
        return NULL;
    npy_intp parts = DIM(bounds_o, 0), nd = DIM(deferred_o, 0), ns = DIM(stack_o, 0), ni = DIM(instack_o, 0);
    const int64_t *bounds = DATA(bounds_o, int64_t), *deferred = DATA(deferred_o, int64_t);
    int64_t total = 0;
    if (DIM(ctl_o, 0) < CTL_SIZE || (parts && DIM(bounds_o, 1) != 2)) {
        PyErr_SetString(PyExc_ValueError, "seed_deferred: bad ctl or bounds shape");
        return NULL;
    }
    for (npy_intp k = 0; k < parts; k++) {
        if (bounds[2 * k] < 0 || bounds[2 * k + 1] > nd) {
            PyErr_SetString(PyExc_ValueError, "seed_deferred: bounds outside deferred");
            return NULL;
        }
        total += bounds[2 * k + 1] > bounds[2 * k] ? bounds[2 * k + 1] - bounds[2 * k] : 0;
    }
    if (total > ns) {
        PyErr_SetString(PyExc_ValueError, "seed_deferred: the stack is too short");
        return NULL;
    }
    int64_t *stack = DATA(stack_o, int64_t), *ctl = DATA(ctl_o, int64_t);
    uint8_t *instack = DATA(instack_o, uint8_t);
    int bad = 0;
    Py_BEGIN_ALLOW_THREADS
    npy_intp sp = 0;
    for (npy_intp k = 0; k < parts && !bad; k++)
        for (int64_t i = bounds[2 * k]; i < bounds[2 * k + 1]; i++) {
            int64_t e = deferred[i];
            if (e < 0 || e >= ni) {
                bad = 1;
                break;
            }
            instack[e] = 1;
            stack[sp++] = e;
        }
    ctl[CTL_SP] = sp;
    ctl[CTL_SEED] = SEED_NONE;
    ctl[CTL_SP0] = sp;
    ctl[CTL_LOWWATER] = sp;
    ctl[CTL_PROBE] = 0; /* the parts probed their own seeds; the flips so far are theirs */
    Py_END_ALLOW_THREADS
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "seed_deferred: a deferred half-edge out of range");
        return NULL;
    }
    Py_RETURN_NONE;
}

/* edge_flags(h_in, signs) -> flags (uint8, m) (see delcheck._repair_kernels.edge_flags) */
static PyObject *py_edge_flags(PyObject *self, PyObject *args)
{
    PyObject *h_o, *signs_o;
    if (!PyArg_ParseTuple(args, "OO:edge_flags", &h_o, &signs_o) || !check_array(h_o, NPY_INT64, 1, 0, "h_in")
        || !check_array(signs_o, NPY_INT8, 1, 0, "signs"))
        return NULL;
    npy_intp n3 = DIM(h_o, 0), m = n3 / 3;
    const int64_t *h = DATA(h_o, int64_t);
    const int8_t *signs = DATA(signs_o, int8_t);
    if (DIM(signs_o, 0) < 3 * m) {
        PyErr_SetString(PyExc_ValueError, "edge_flags: signs shorter than the half-edges");
        return NULL;
    }
    npy_intp dims[1] = {m};
    PyObject *flags_o = PyArray_ZEROS(1, dims, NPY_UINT8, 0);
    if (flags_o == NULL)
        return NULL;
    uint8_t *flags = DATA(flags_o, uint8_t);
    int bad = 0;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp s = 0; s < m && !bad; s++) {
        int f = 0;
        for (int j = 0; j < 3; j++) {
            int64_t e = 3 * s + j, tw = h[e];
            if (tw >= 3 * m) {
                bad = 1;
                break;
            }
            if (tw >= 0 && signs[min64(e, tw)] == 1)
                f |= 1 << j;
            if (tw < e)
                f |= 8 << j;
        }
        flags[s] = (uint8_t)f;
    }
    Py_END_ALLOW_THREADS
    if (bad) {
        Py_DECREF(flags_o);
        PyErr_SetString(PyExc_ValueError, "edge_flags: a twin out of range");
        return NULL;
    }
    return flags_o;
}

/* ---- statistics: hash tables of edge keys and vertex triples (see _repair_kernels) */

#define BITMAP_BITS 24 /* a 2 MB prefilter (fits in cache) in front of the hash tables */
#define BITMAP_MASK ((1 << BITMAP_BITS) - 1)
#define BITMAP_WORDS (1 << (BITMAP_BITS - 6))

static inline int64_t hash_slot(int64_t key, int64_t mask)
{
    uint64_t h = (uint64_t)key * 0x9E3779B97F4A7C15ull;
    return (int64_t)((h >> 20) & (uint64_t)mask);
}

static inline int64_t triple_key(int64_t a, int64_t b, int64_t c, int64_t *lo, int64_t *mid, int64_t *hi)
{
    int64_t l = a < b ? (a < c ? a : c) : (b < c ? b : c);
    int64_t h = a > b ? (a > c ? a : c) : (b > c ? b : c);
    *lo = l;
    *hi = h;
    *mid = a + b + c - l - h;
    /* (wraps modulo 2**64: done in uint64, where overflow is defined in C) */
    return (int64_t)(((uint64_t)l * 0x100000001B3ull + (uint64_t)*mid) * 0x1000193ull + (uint64_t)h);
}

static int64_t table_size(int64_t count)
{
    int64_t size = 16;
    while (size < 2 * count + 16)
        size *= 2;
    return size;
}

static inline void bit_set(uint64_t *bitmap, int64_t key)
{
    int64_t b = hash_slot(key, BITMAP_MASK);
    bitmap[b >> 6] |= (uint64_t)1 << (b & 63);
}

static inline int bit_test(const uint64_t *bitmap, int64_t key)
{
    int64_t b = hash_slot(key, BITMAP_MASK);
    return (bitmap[b >> 6] & ((uint64_t)1 << (b & 63))) != 0;
}

/* table of the rows s of tris (m, 3) with use[s], keyed by vertex set; NULL when out of memory */
static int64_t *triangle_table(const int64_t *tris, npy_intp m, const uint8_t *use, uint64_t *bitmap,
                               int64_t *size_out)
{
    int64_t count = 0;
    for (npy_intp s = 0; s < m; s++)
        count += use[s] != 0;
    int64_t size = table_size(count), mask = size - 1, lo, mid, hi;
    int64_t *table = malloc((size_t)size * sizeof(int64_t));
    if (table == NULL)
        return NULL;
    for (int64_t i = 0; i < size; i++)
        table[i] = -1;
    memset(bitmap, 0, BITMAP_WORDS * sizeof(uint64_t));
    for (npy_intp s = 0; s < m; s++) {
        if (!use[s])
            continue;
        int64_t key = triple_key(tris[3 * s], tris[3 * s + 1], tris[3 * s + 2], &lo, &mid, &hi);
        bit_set(bitmap, key);
        int64_t i = hash_slot(key, mask);
        while (table[i] >= 0)
            i = (i + 1) & mask;
        table[i] = s;
    }
    *size_out = size;
    return table;
}

/* the smallest row of tris in table with vertex set {a, b, c}, or -1 */
static int64_t triangle_lookup(const int64_t *table, int64_t size, const uint64_t *bitmap, const int64_t *tris,
                               int64_t a, int64_t b, int64_t c)
{
    int64_t lo, mid, hi, xl, xm, xh;
    int64_t key = triple_key(a, b, c, &lo, &mid, &hi);
    if (!bit_test(bitmap, key))
        return -1;
    int64_t mask = size - 1, i = hash_slot(key, mask), best = -1;
    while (table[i] >= 0) {
        int64_t s = table[i];
        triple_key(tris[3 * s], tris[3 * s + 1], tris[3 * s + 2], &xl, &xm, &xh);
        if (xl == lo && xm == mid && xh == hi && (best < 0 || s < best))
            best = s;
        i = (i + 1) & mask;
    }
    return best;
}

/* flip_stats(T, H, made, m, tris_in, removed, nremoved, n, inp, src) -> edges_changed
 * (see delcheck._repair_kernels.flip_stats) */
static PyObject *py_flip_stats(PyObject *self, PyObject *args)
{
    PyObject *T_o, *H_o, *made_o, *tris_o, *removed_o, *inp_o, *src_o;
    Py_ssize_t m, nremoved;
    long long n;
    if (!PyArg_ParseTuple(args, "OOOnOOnLOO:flip_stats", &T_o, &H_o, &made_o, &m, &tris_o, &removed_o, &nremoved,
                          &n, &inp_o, &src_o))
        return NULL;
    if (!check_array(T_o, NPY_INT64, 1, 0, "T") || !check_array(H_o, NPY_INT64, 1, 0, "H")
        || !check_array(made_o, NPY_UINT8, 1, 0, "made") || !check_array(tris_o, NPY_INT64, 2, 0, "tris_in")
        || !check_array(removed_o, NPY_INT64, 1, 0, "removed") || !check_array(inp_o, NPY_UINT8, 1, 1, "inp")
        || !check_array(src_o, NPY_INT64, 1, 1, "src"))
        return NULL;
    npy_intp m_in = DIM(tris_o, 0);
    if (m < 0 || DIM(T_o, 0) < 3 * m || DIM(H_o, 0) < 3 * m || DIM(made_o, 0) < 3 * m || DIM(inp_o, 0) < 3 * m
        || DIM(src_o, 0) < m || (m_in && DIM(tris_o, 1) != 3) || nremoved < 0 || nremoved > DIM(removed_o, 0)) {
        PyErr_SetString(PyExc_ValueError, "flip_stats: arrays of the wrong shape");
        return NULL;
    }
    const int64_t *T = DATA(T_o, int64_t), *H = DATA(H_o, int64_t), *tris_in = DATA(tris_o, int64_t);
    const int64_t *removed = DATA(removed_o, int64_t);
    const uint8_t *made = DATA(made_o, uint8_t);
    uint8_t *inp = DATA(inp_o, uint8_t);
    int64_t *src = DATA(src_o, int64_t);
    int64_t changed_edges = 0;
    int nomem = 0;
    Py_BEGIN_ALLOW_THREADS
    int64_t size = table_size(nremoved), mask = size - 1;
    int64_t *table = malloc((size_t)size * sizeof(int64_t));
    uint64_t *bitmap = calloc(BITMAP_WORDS, sizeof(uint64_t));
    uint8_t *same = calloc((size_t)m_in + 1, 1);
    int64_t *ttable = NULL;
    if (table == NULL || bitmap == NULL || same == NULL) {
        nomem = 1;
        goto done;
    }
    for (int64_t i = 0; i < size; i++)
        table[i] = -1;
    for (npy_intp i = 0; i < nremoved; i++) {
        int64_t key = removed[i];
        bit_set(bitmap, key);
        int64_t j = hash_slot(key, mask);
        while (table[j] >= 0 && table[j] != key)
            j = (j + 1) & mask;
        table[j] = key;
    }
    for (int64_t e = 0; e < 3 * (int64_t)m; e++) {
        int64_t tw = H[e];
        if (0 <= tw && tw < e)
            continue;
        int v = 1 - made[e];
        if (v == 0 && nremoved > 0) {
            int64_t a = T[e], b = T[next_he(e)];
            int64_t key = (a < b ? a : b) * (int64_t)n + (a < b ? b : a);
            if (bit_test(bitmap, key)) {
                int64_t j = hash_slot(key, mask);
                while (table[j] >= 0) {
                    if (table[j] == key) {
                        v = 1;
                        break;
                    }
                    j = (j + 1) & mask;
                }
            }
        }
        if (v == 0)
            changed_edges++;
        inp[e] = (uint8_t)v;
        if (tw >= 0)
            inp[tw] = (uint8_t)v;
    }
    int64_t candidates = 0;
    for (npy_intp s = 0; s < m; s++) {
        int64_t a = T[3 * s], b = T[3 * s + 1], c = T[3 * s + 2];
        if (s < m_in) {
            int64_t x = tris_in[3 * s], y = tris_in[3 * s + 1], z = tris_in[3 * s + 2];
            if ((a == x || a == y || a == z) && (b == x || b == y || b == z) && (c == x || c == y || c == z)) {
                same[s] = 1;
                src[s] = s;
                continue;
            }
        }
        if (inp[3 * s] != 0 && inp[3 * s + 1] != 0 && inp[3 * s + 2] != 0) {
            src[s] = -2;
            candidates++;
        } else
            src[s] = -1;
    }
    if (candidates) {
        for (npy_intp s = 0; s < m_in; s++)
            same[s] = !same[s]; /* now: changed */
        int64_t tsize;
        ttable = triangle_table(tris_in, m_in, same, bitmap, &tsize);
        if (ttable == NULL) {
            nomem = 1;
            goto done;
        }
        for (npy_intp s = 0; s < m; s++)
            if (src[s] == -2)
                src[s] = triangle_lookup(ttable, tsize, bitmap, tris_in, T[3 * s], T[3 * s + 1], T[3 * s + 2]);
    }
done:
    free(table);
    free(bitmap);
    free(same);
    free(ttable);
    Py_END_ALLOW_THREADS
    if (nomem)
        return PyErr_NoMemory();
    return PyLong_FromLongLong(changed_edges);
}

/* check_flipped(xy, T, H, T_ref, signs_ref, used, changed) -> (status, boundary, cocircular)
 * (see delcheck._repair_kernels.check_flipped) */
static PyObject *py_check_flipped(PyObject *self, PyObject *args)
{
    PyObject *xy_o, *T_o, *H_o, *Tr_o, *sr_o, *used_o, *changed_o;
    if (!PyArg_ParseTuple(args, "OOOOOOO:check_flipped", &xy_o, &T_o, &H_o, &Tr_o, &sr_o, &used_o, &changed_o))
        return NULL;
    if (!check_points(xy_o, "xy") || !check_array(T_o, NPY_INT64, 1, 0, "T") || !check_array(H_o, NPY_INT64, 1, 0, "H")
        || !check_array(Tr_o, NPY_INT64, 1, 0, "T_ref") || !check_array(sr_o, NPY_INT8, 1, 0, "signs_ref")
        || !check_array(used_o, NPY_UINT8, 1, 1, "used") || !check_array(changed_o, NPY_UINT8, 1, 1, "changed"))
        return NULL;
    npy_intp n = DIM(xy_o, 0), m3 = DIM(T_o, 0), st = DIM(xy_o, 1);
    if (DIM(H_o, 0) != m3 || DIM(Tr_o, 0) != m3 || DIM(sr_o, 0) != m3 || m3 % 3 != 0)
        return Py_BuildValue("iii", CHECK_WRONG, 0, 0);
    if (DIM(used_o, 0) < n || DIM(changed_o, 0) < m3 / 3) {
        PyErr_SetString(PyExc_ValueError, "check_flipped: scratch arrays too short");
        return NULL;
    }
    const double *xy = DATA(xy_o, double);
    const int64_t *T = DATA(T_o, int64_t), *H = DATA(H_o, int64_t), *T_ref = DATA(Tr_o, int64_t);
    const int8_t *signs_ref = DATA(sr_o, int8_t);
    uint8_t *used = DATA(used_o, uint8_t), *changed = DATA(changed_o, uint8_t);
    int status = CHECK_OK;
    int64_t boundary = 0, cocircular = 0;
    Py_BEGIN_ALLOW_THREADS
    npy_intp m = m3 / 3;
    for (npy_intp t = 0; t < m; t++) {
        if (t + AHEAD < m) { /* bound by memory latency (vertex ids in no spatial order), as lawson */
            npy_intp u = 3 * (t + AHEAD);
            if (0 <= T[u] && T[u] < n && 0 <= T[u + 1] && T[u + 1] < n && 0 <= T[u + 2] && T[u + 2] < n) {
                PREFETCH(xy + T[u] * st);
                PREFETCH(xy + T[u + 1] * st);
                PREFETCH(xy + T[u + 2] * st);
            }
        }
        int64_t a = T[3 * t], b = T[3 * t + 1], c = T[3 * t + 2];
        if (a < 0 || a >= n || b < 0 || b >= n || c < 0 || c >= n) {
            status = CHECK_WRONG;
            goto wrong;
        }
        used[a] = 1;
        used[b] = 1;
        used[c] = 1;
        if (a == T_ref[3 * t] && b == T_ref[3 * t + 1] && c == T_ref[3 * t + 2]) {
            changed[t] = 0;
            continue;
        }
        changed[t] = 1;
        int r = orient2d_exact_kernel(RX(a), RY(a), RX(b), RY(b), RX(c), RY(c));
        if (r == UNDECIDED)
            status = CHECK_UNSURE;
        else if (r != 1) {
            status = CHECK_WRONG;
            goto wrong;
        }
    }
    for (npy_intp v = 0; v < n; v++)
        if (used[v] == 0) {
            status = CHECK_WRONG;
            goto wrong;
        }
    for (npy_intp e = 0; e < m3; e++) {
        if (e + AHEAD < m3) {
            int64_t g = H[e + AHEAD];
            if (0 <= g && g < m3) {
                PREFETCH(H + g);
                PREFETCH(T + g);
            }
        }
        if (e + AHEAD / 2 < m3) {
            npy_intp u = e + AHEAD / 2;
            int64_t g = H[u];
            if (u < g && g < m3) { /* (ids already checked in range) */
                PREFETCH(xy + T[u] * st);
                PREFETCH(xy + T[prev_he(g)] * st);
            }
        }
        int64_t f = H[e];
        if (f < 0) {
            if (f != -1) {
                status = CHECK_WRONG;
                goto wrong;
            }
            boundary++;
            continue;
        }
        if (f >= m3 || H[f] != e || T[e] != T[next_he(f)] || T[next_he(e)] != T[f]) {
            status = CHECK_WRONG;
            goto wrong;
        }
        if (f < e)
            continue;
        if (changed[e / 3] == 0 && changed[f / 3] == 0) {
            int s = signs_ref[e];
            if (s == 0) {
                cocircular++;
                continue;
            }
            if (s == -1)
                continue;
        }
        int64_t a = T[e], b = T[next_he(e)], c = T[prev_he(e)], d = T[prev_he(f)];
        int s = incircle_exact_kernel(RX(a), RY(a), RX(b), RY(b), RX(c), RY(c), RX(d), RY(d));
        if (s == UNDECIDED)
            status = CHECK_UNSURE;
        else if (s == 0)
            cocircular++;
        else if (s > 0) {
            status = CHECK_WRONG;
            goto wrong;
        }
    }
wrong:
    if (status == CHECK_WRONG)
        boundary = cocircular = 0;
    Py_END_ALLOW_THREADS
    return Py_BuildValue("iLL", status, (long long)boundary, (long long)cocircular);
}

#undef RX
#undef RY

/* ------------------------------------------------------------------------ */
/* Repair kernels: the rebuild (insertion order, Delaunay build, finish,
 * reconcile) and the placement of its triangles in the input's slots
 * (rebuild_stats and the edge-key helpers), ports of delcheck._repair_kernels. */

enum { BUILD_OK, BUILD_UNDECIDED, BUILD_COLLINEAR, BUILD_STUCK, BUILD_DUPLICATE, BUILD_CANCELLED };

#define IDX int32_t
#define SFX _32
#include "_core_build.h"
#undef IDX
#undef SFX
#define IDX int64_t
#define SFX _64
#include "_core_build.h"
#undef IDX
#undef SFX

#define HILBERT_BITS 16
#define FIRST_ROUND 1024 /* points of the coarsest round (about) */

/* the Hilbert curve by a state table: digit and next state of state s, quadrant 2 * xbit + ybit */
static const int64_t H_DIGIT[16] = {0, 1, 3, 2, 0, 3, 1, 2, 2, 3, 1, 0, 2, 1, 3, 0};
static const int64_t H_NEXT[16] = {1, 0, 3, 0, 0, 2, 1, 1, 2, 1, 2, 3, 3, 3, 0, 2};

static inline int64_t clamp_grid(double t, int64_t side)
{
    int64_t x = (int64_t)t; /* (truncation, as Python's int()) */
    return x < 0 ? 0 : (x > side ? side : x);
}

/* ids in the biased randomized insertion order of delcheck._repair_kernels.insertion_order, into out;
 * keys, key2, idx, idx2: scratch of k; count: scratch of 2**13 + 1 */
static void insertion_order_c(const double *px, const double *py, const int64_t *ids, int64_t k, int64_t *out,
                              int64_t *keys, int64_t *key2, int64_t *idx, int64_t *idx2, int64_t *count)
{
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (int64_t i = 0; i < k; i++) {
        int64_t v = ids[i];
        xmin = px[v] < xmin ? px[v] : xmin;
        xmax = px[v] > xmax ? px[v] : xmax;
        ymin = py[v] < ymin ? py[v] : ymin;
        ymax = py[v] > ymax ? py[v] : ymax;
    }
    int64_t side = ((int64_t)1 << HILBERT_BITS) - 1;
    /* halve before subtracting: the extent of finite coordinates may overflow */
    double wx = xmax * 0.5 - xmin * 0.5, wy = ymax * 0.5 - ymin * 0.5;
    wx = wx > 0 ? wx : 1.0;
    wy = wy > 0 ? wy : 1.0;
    for (int64_t i = 0; i < k; i++) {
        int64_t v = ids[i];
        int64_t x = clamp_grid((px[v] * 0.5 - xmin * 0.5) / wx * (double)side, side);
        int64_t y = clamp_grid((py[v] * 0.5 - ymin * 0.5) / wy * (double)side, side);
        int64_t d = 0, state = 0;
        for (int level = HILBERT_BITS - 1; level >= 0; level--) {
            int64_t qd = 4 * state + 2 * ((x >> level) & 1) + ((y >> level) & 1);
            d = (d << 2) | H_DIGIT[qd];
            state = H_NEXT[qd];
        }
        keys[i] = d;
    }
    int64_t rounds = 0;
    while (((int64_t)FIRST_ROUND << rounds) < k)
        rounds++;
    for (int64_t i = 0; i < k; i++) {
        uint64_t h = (uint64_t)(i + 1) * 0x9E3779B97F4A7C15ull;
        h ^= h >> 29;
        h *= 0xBF58476D1CE4E5B9ull;
        h ^= h >> 32;
        int64_t r = 0; /* trailing one bits: 0 with probability 1/2, 1 with 1/4, ... */
        while (r < rounds && ((h >> r) & 1) == 1)
            r++;
        keys[i] |= (rounds - r) << (2 * HILBERT_BITS);
    }
    int nbits = 2 * HILBERT_BITS;
    while (((int64_t)1 << (nbits - 2 * HILBERT_BITS)) <= rounds)
        nbits++;
    /* stable LSD radix argsort, 13-bit digits; keys travel with their indices */
    const int width = 13;
    const int64_t nb = (int64_t)1 << width;
    for (int64_t i = 0; i < k; i++)
        idx[i] = i;
    for (int shift = 0; shift < nbits; shift += width) {
        memset(count, 0, (size_t)(nb + 1) * sizeof(int64_t));
        for (int64_t i = 0; i < k; i++)
            count[((keys[i] >> shift) & (nb - 1)) + 1]++;
        for (int64_t b = 0; b < nb; b++)
            count[b + 1] += count[b];
        for (int64_t i = 0; i < k; i++) {
            int64_t x = keys[i], b = (x >> shift) & (nb - 1), c = count[b];
            key2[c] = x;
            idx2[c] = idx[i];
            count[b] = c + 1;
        }
        int64_t *t = idx;
        idx = idx2;
        idx2 = t;
        t = keys;
        keys = key2;
        key2 = t;
    }
    for (int64_t i = 0; i < k; i++)
        out[i] = ids[idx[i]];
}

static PyObject *new_array(int nd, npy_intp d0, npy_intp d1, int type)
{
    npy_intp dims[2] = {d0, d1};
    return PyArray_EMPTY(nd, dims, type, 0);
}

/* insertion_order(px, py, ids) -> ids in their insertion order */
static PyObject *py_insertion_order(PyObject *self, PyObject *args)
{
    PyObject *px, *py, *ids;
    if (!PyArg_ParseTuple(args, "OOO:insertion_order", &px, &py, &ids) || !check_array(px, NPY_FLOAT64, 1, 0, "px")
        || !check_array(py, NPY_FLOAT64, 1, 0, "py") || !check_array(ids, NPY_INT64, 1, 0, "ids"))
        return NULL;
    npy_intp k = DIM(ids, 0), n = DIM(px, 0);
    if (DIM(py, 0) != n) {
        PyErr_SetString(PyExc_ValueError, "insertion_order: px and py differ in length");
        return NULL;
    }
    const int64_t *id = DATA(ids, int64_t);
    for (npy_intp i = 0; i < k; i++)
        if (id[i] < 0 || id[i] >= n) {
            PyErr_SetString(PyExc_ValueError, "insertion_order: an id out of range");
            return NULL;
        }
    PyObject *out = new_array(1, k, 0, NPY_INT64);
    int64_t *scratch = malloc(((size_t)4 * (size_t)k + ((size_t)1 << 13) + 1) * sizeof(int64_t));
    if (out == NULL || scratch == NULL) {
        Py_XDECREF(out);
        free(scratch);
        return PyErr_NoMemory();
    }
    Py_BEGIN_ALLOW_THREADS
    insertion_order_c(DATA(px, double), DATA(py, double), id, k, DATA(out, int64_t), scratch, scratch + k,
                      scratch + 2 * k, scratch + 3 * k, scratch + 4 * k);
    Py_END_ALLOW_THREADS
    free(scratch);
    return out;
}

/* rebuild(px, py, ids, cancel, index) -> (T, H, m, order, q, status, degenerate)
 * (see delcheck._repair_kernels.rebuild; index: an empty int32 or int64 array, the dtype of T and H) */
static PyObject *py_rebuild(PyObject *self, PyObject *args)
{
    PyObject *px, *py, *ids, *cancel, *index;
    if (!PyArg_ParseTuple(args, "OOOOO:rebuild", &px, &py, &ids, &cancel, &index)
        || !check_array(px, NPY_FLOAT64, 1, 0, "px") || !check_array(py, NPY_FLOAT64, 1, 0, "py")
        || !check_array(ids, NPY_INT64, 1, 0, "ids") || !check_array(cancel, NPY_INT64, 1, 0, "cancel"))
        return NULL;
    if (!PyArray_Check(index) || (PyArray_TYPE((PyArrayObject *)index) != NPY_INT32
                                  && PyArray_TYPE((PyArrayObject *)index) != NPY_INT64)) {
        PyErr_SetString(PyExc_TypeError, "rebuild: index must be an int32 or int64 array");
        return NULL;
    }
    int wide = PyArray_TYPE((PyArrayObject *)index) == NPY_INT64;
    npy_intp k = DIM(ids, 0), n = DIM(px, 0);
    if (DIM(py, 0) != n || DIM(cancel, 0) < 1 || (!wide && 6 * (int64_t)k + 64 >= ((int64_t)1 << 31))) {
        PyErr_SetString(PyExc_ValueError, "rebuild: px, py, cancel or the index type do not fit");
        return NULL;
    }
    const int64_t *id = DATA(ids, int64_t);
    for (npy_intp i = 0; i < k; i++)
        if (id[i] < 0 || id[i] >= n) {
            PyErr_SetString(PyExc_ValueError, "rebuild: an id out of range");
            return NULL;
        }
    int itype = wide ? NPY_INT64 : NPY_INT32;
    size_t isz = wide ? 8 : 4;
    npy_intp cap = 2 * k + 8;
    PyObject *T = new_array(1, 3 * cap, 0, itype), *H = new_array(1, 3 * cap, 0, itype);
    PyObject *order = new_array(1, k, 0, NPY_INT64), *q = new_array(2, k, 2, NPY_FLOAT64);
    int64_t *scratch = malloc(((size_t)4 * (size_t)k + ((size_t)1 << 13) + 1) * sizeof(int64_t));
    /* mark, cavity, stack (cap each), start_tri (k + 1), bu, bv, btw (cap + 2 each) */
    char *work = malloc(isz * (size_t)(3 * cap + (k + 1) + 3 * (cap + 2)));
    if (T == NULL || H == NULL || order == NULL || q == NULL || scratch == NULL || work == NULL) {
        Py_XDECREF(T);
        Py_XDECREF(H);
        Py_XDECREF(order);
        Py_XDECREF(q);
        free(scratch);
        free(work);
        return PyErr_NoMemory();
    }
    int64_t m = 0;
    int status, degenerate;
    const volatile int64_t *stop = DATA(cancel, int64_t);
    Py_BEGIN_ALLOW_THREADS
    const double *x = DATA(px, double), *y = DATA(py, double);
    int64_t *ord = DATA(order, int64_t);
    double *qq = DATA(q, double);
    insertion_order_c(x, y, id, k, ord, scratch, scratch + k, scratch + 2 * k, scratch + 3 * k, scratch + 4 * k);
    for (npy_intp i = 0; i < k; i++) {
        qq[2 * i] = x[ord[i]];
        qq[2 * i + 1] = y[ord[i]];
    }
    if (wide) {
        int64_t *w = (int64_t *)work;
        status = delaunay_build_64(qq, k, stop, DATA(T, int64_t), DATA(H, int64_t), w, w + 3 * cap, w + cap,
                                   w + 2 * cap, w + 3 * cap + k + 1, w + 4 * cap + k + 3, w + 5 * cap + k + 5, &m,
                                   &degenerate);
    } else {
        int32_t *w = (int32_t *)work;
        status = delaunay_build_32(qq, k, stop, DATA(T, int32_t), DATA(H, int32_t), w, w + 3 * cap, w + cap,
                                   w + 2 * cap, w + 3 * cap + k + 1, w + 4 * cap + k + 3, w + 5 * cap + k + 5, &m,
                                   &degenerate);
    }
    Py_END_ALLOW_THREADS
    free(scratch);
    free(work);
    return Py_BuildValue("NNLNNiO", T, H, (long long)m, order, q, status, degenerate ? Py_True : Py_False);
}

/* T and H of a build (int32 or int64, the same), at least 3m long */
static int build_arrays(PyObject *T, PyObject *H, int64_t m, const char *fname, int *wide)
{
    if (!PyArray_Check(T) || !PyArray_Check(H)) {
        PyErr_Format(PyExc_TypeError, "%s: T and H must be numpy arrays", fname);
        return 0;
    }
    int t = PyArray_TYPE((PyArrayObject *)T);
    if ((t != NPY_INT32 && t != NPY_INT64) || !check_array(T, t, 1, 1, "T") || !check_array(H, t, 1, 1, "H"))
        return 0;
    if (m < 0 || DIM(T, 0) < 3 * m || DIM(H, 0) < 3 * m) {
        PyErr_Format(PyExc_ValueError, "%s: T and H shorter than 3 m", fname);
        return 0;
    }
    *wide = t == NPY_INT64;
    return 1;
}

/* finish(T, H, m, order, n) -> (triangles, edge_keys) (see delcheck._repair_kernels.finish) */
static PyObject *py_finish(PyObject *self, PyObject *args)
{
    PyObject *T, *H, *order;
    long long m, n;
    int wide;
    if (!PyArg_ParseTuple(args, "OOLOL:finish", &T, &H, &m, &order, &n) || !build_arrays(T, H, m, "finish", &wide)
        || !check_array(order, NPY_INT64, 1, 0, "order"))
        return NULL;
    int64_t k = DIM(order, 0);
    PyObject *tri = new_array(2, m, 3, NPY_INT64), *keys = new_array(1, 3 * m, 0, NPY_INT64);
    if (tri == NULL || keys == NULL) {
        Py_XDECREF(tri);
        Py_XDECREF(keys);
        return NULL;
    }
    int64_t r, nk;
    Py_BEGIN_ALLOW_THREADS
    if (wide)
        r = finish_build_64(DATA(T, int64_t), m, DATA(order, int64_t), k, n, DATA(tri, int64_t), DATA(keys, int64_t),
                            &nk);
    else
        r = finish_build_32(DATA(T, int32_t), m, DATA(order, int64_t), k, n, DATA(tri, int64_t), DATA(keys, int64_t),
                            &nk);
    Py_END_ALLOW_THREADS
    npy_intp d_tri[2] = {r, 3}, d_keys[1] = {nk};
    PyArray_Dims s_tri = {d_tri, 2}, s_keys = {d_keys, 1};
    PyObject *a = PyArray_Resize((PyArrayObject *)tri, &s_tri, 0, NPY_CORDER);
    PyObject *b = a == NULL ? NULL : PyArray_Resize((PyArrayObject *)keys, &s_keys, 0, NPY_CORDER);
    Py_XDECREF(a);
    Py_XDECREF(b);
    if (b == NULL) {
        Py_DECREF(tri);
        Py_DECREF(keys);
        return NULL;
    }
    return Py_BuildValue("NN", tri, keys);
}

/* reconcile(T, H, m, q, us, vs) -> (status, flips) (see delcheck._repair_kernels.reconcile) */
static PyObject *py_reconcile(PyObject *self, PyObject *args)
{
    PyObject *T, *H, *q, *us, *vs;
    long long m;
    int wide;
    if (!PyArg_ParseTuple(args, "OOLOOO:reconcile", &T, &H, &m, &q, &us, &vs)
        || !build_arrays(T, H, m, "reconcile", &wide) || !check_array(q, NPY_FLOAT64, 2, 0, "q")
        || !check_array(us, NPY_INT64, 1, 0, "us") || !check_array(vs, NPY_INT64, 1, 0, "vs"))
        return NULL;
    int64_t k = DIM(q, 0), nuv = DIM(us, 0);
    if (DIM(q, 1) != 2 || DIM(vs, 0) != nuv) {
        PyErr_SetString(PyExc_ValueError, "reconcile: q must be (k, 2), us and vs of one length");
        return NULL;
    }
    int64_t *vh = malloc(2 * (size_t)(k + 1) * sizeof(int64_t));
    if (vh == NULL)
        return PyErr_NoMemory();
    int64_t flips;
    int status;
    Py_BEGIN_ALLOW_THREADS
    if (wide)
        status = reconcile_build_64(DATA(T, int64_t), DATA(H, int64_t), m, DATA(q, double), k, DATA(us, int64_t),
                                    DATA(vs, int64_t), nuv, vh, vh + k + 1, &flips);
    else
        status = reconcile_build_32(DATA(T, int32_t), DATA(H, int32_t), m, DATA(q, double), k, DATA(us, int64_t),
                                    DATA(vs, int64_t), nuv, vh, vh + k + 1, &flips);
    Py_END_ALLOW_THREADS
    free(vh);
    return Py_BuildValue("iL", status, (long long)flips);
}

/* rebuild_stats(tri, tris_in, flags, out, src) (see delcheck._repair_kernels.rebuild_stats) */
static PyObject *py_rebuild_stats(PyObject *self, PyObject *args)
{
    PyObject *tri_o, *tin_o, *flags_o, *out_o, *src_o;
    if (!PyArg_ParseTuple(args, "OOOOO:rebuild_stats", &tri_o, &tin_o, &flags_o, &out_o, &src_o)
        || !check_array(tri_o, NPY_INT64, 2, 0, "tri") || !check_array(tin_o, NPY_INT64, 2, 0, "tris_in")
        || !check_array(flags_o, NPY_UINT8, 1, 0, "flags") || !check_array(out_o, NPY_INT64, 2, 1, "out")
        || !check_array(src_o, NPY_INT64, 1, 1, "src"))
        return NULL;
    npy_intp m = DIM(tin_o, 0), mt = DIM(tri_o, 0);
    if ((m && DIM(tin_o, 1) != 3) || (mt && DIM(tri_o, 1) != 3) || DIM(flags_o, 0) < m || DIM(out_o, 0) < m
        || (m && DIM(out_o, 1) != 3) || DIM(src_o, 0) != m || mt > m) {
        PyErr_SetString(PyExc_ValueError, "rebuild_stats: arrays of the wrong shape");
        return NULL;
    }
    const int64_t *tri = DATA(tri_o, int64_t), *tris_in = DATA(tin_o, int64_t);
    const uint8_t *flags = DATA(flags_o, uint8_t);
    int64_t *out = DATA(out_o, int64_t), *src = DATA(src_o, int64_t);
    int nomem = 0, bad = 0;
    Py_BEGIN_ALLOW_THREADS
    uint64_t *rebuilt = calloc(BITMAP_WORDS, sizeof(uint64_t)), *bitmap = malloc(BITMAP_WORDS * sizeof(uint64_t));
    uint8_t *cand = malloc((size_t)m + 1), *is_new = malloc((size_t)mt + 1);
    int64_t *table = NULL, size = 0, lo, mid, hi;
    if (rebuilt == NULL || bitmap == NULL || cand == NULL || is_new == NULL) {
        nomem = 1;
        goto done;
    }
    for (npy_intp j = 0; j < mt; j++)
        bit_set(rebuilt, triple_key(tri[3 * j], tri[3 * j + 1], tri[3 * j + 2], &lo, &mid, &hi));
    for (npy_intp s = 0; s < m; s++) {
        int ok = (flags[s] & 7) == 0;
        if (ok)
            ok = bit_test(rebuilt, triple_key(tris_in[3 * s], tris_in[3 * s + 1], tris_in[3 * s + 2], &lo, &mid, &hi));
        cand[s] = (uint8_t)ok;
    }
    table = triangle_table(tris_in, m, cand, bitmap, &size);
    if (table == NULL) {
        nomem = 1;
        goto done;
    }
    for (npy_intp s = 0; s < m; s++)
        src[s] = -1;
    for (npy_intp j = 0; j < mt; j++) {
        int64_t s = triangle_lookup(table, size, bitmap, tris_in, tri[3 * j], tri[3 * j + 1], tri[3 * j + 2]);
        if (s >= 0) {
            out[3 * s] = tris_in[3 * s];
            out[3 * s + 1] = tris_in[3 * s + 1];
            out[3 * s + 2] = tris_in[3 * s + 2];
            src[s] = s;
        }
        is_new[j] = s < 0;
    }
    npy_intp s = 0;
    for (npy_intp j = 0; j < mt; j++) {
        if (!is_new[j])
            continue;
        while (s < m && src[s] >= 0)
            s++;
        if (s >= m) {
            bad = 1;
            break;
        }
        out[3 * s] = tri[3 * j];
        out[3 * s + 1] = tri[3 * j + 1];
        out[3 * s + 2] = tri[3 * j + 2];
        s++;
    }
done:
    free(rebuilt);
    free(bitmap);
    free(cand);
    free(is_new);
    free(table);
    Py_END_ALLOW_THREADS
    if (nomem)
        return PyErr_NoMemory();
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "rebuild_stats: more new triangles than free slots");
        return NULL;
    }
    Py_RETURN_NONE;
}

/* input_edge_keys(tris_in, flags, n, ikeys) -> count (see delcheck._repair_kernels.input_edge_keys) */
static PyObject *py_input_edge_keys(PyObject *self, PyObject *args)
{
    PyObject *tin_o, *flags_o, *keys_o;
    long long n;
    if (!PyArg_ParseTuple(args, "OOLO:input_edge_keys", &tin_o, &flags_o, &n, &keys_o)
        || !check_array(tin_o, NPY_INT64, 2, 0, "tris_in") || !check_array(flags_o, NPY_UINT8, 1, 0, "flags")
        || !check_array(keys_o, NPY_INT64, 1, 1, "ikeys"))
        return NULL;
    npy_intp m = DIM(tin_o, 0);
    if ((m && DIM(tin_o, 1) != 3) || DIM(flags_o, 0) < m || DIM(keys_o, 0) < 3 * m) {
        PyErr_SetString(PyExc_ValueError, "input_edge_keys: arrays of the wrong shape");
        return NULL;
    }
    const int64_t *t = DATA(tin_o, int64_t);
    const uint8_t *flags = DATA(flags_o, uint8_t);
    int64_t *ikeys = DATA(keys_o, int64_t), r = 0;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp s = 0; s < m; s++) {
        int f = flags[s];
        for (int j = 0; j < 3; j++)
            if (((f >> (3 + j)) & 1) && !((f >> j) & 1)) {
                int64_t a = t[3 * s + j], b = t[3 * s + (j + 1) % 3];
                ikeys[r++] = (a < b ? a : b) * (int64_t)n + (a < b ? b : a);
            }
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromLongLong(r);
}

/* sorted_difference(a, b) -> the values of the sorted, duplicate-free a not in the sorted b */
static PyObject *py_sorted_difference(PyObject *self, PyObject *args)
{
    PyObject *a_o, *b_o;
    if (!PyArg_ParseTuple(args, "OO:sorted_difference", &a_o, &b_o) || !check_array(a_o, NPY_INT64, 1, 0, "a")
        || !check_array(b_o, NPY_INT64, 1, 0, "b"))
        return NULL;
    npy_intp na = DIM(a_o, 0), nb = DIM(b_o, 0);
    PyObject *out_o = new_array(1, na, 0, NPY_INT64);
    if (out_o == NULL)
        return NULL;
    const int64_t *a = DATA(a_o, int64_t), *b = DATA(b_o, int64_t);
    int64_t *out = DATA(out_o, int64_t);
    npy_intp i = 0, j = 0, r = 0;
    Py_BEGIN_ALLOW_THREADS
    while (i < na) {
        if (j < nb && b[j] < a[i])
            j++;
        else if (j < nb && b[j] == a[i]) {
            i++;
            j++;
        } else
            out[r++] = a[i++];
    }
    Py_END_ALLOW_THREADS
    npy_intp d[1] = {r};
    PyArray_Dims s = {d, 1};
    PyObject *x = PyArray_Resize((PyArrayObject *)out_o, &s, 0, NPY_CORDER);
    if (x == NULL) {
        Py_DECREF(out_o);
        return NULL;
    }
    Py_DECREF(x);
    return out_o;
}

/* shared_candidates(a, b) -> (na, nb) (see delcheck._repair_kernels.shared_candidates) */
static PyObject *py_shared_candidates(PyObject *self, PyObject *args)
{
    PyObject *a_o, *b_o;
    if (!PyArg_ParseTuple(args, "OO:shared_candidates", &a_o, &b_o) || !check_array(a_o, NPY_INT64, 1, 1, "a")
        || !check_array(b_o, NPY_INT64, 1, 1, "b"))
        return NULL;
    npy_intp la = DIM(a_o, 0), lb = DIM(b_o, 0), na = 0, nb = 0;
    int64_t *a = DATA(a_o, int64_t), *b = DATA(b_o, int64_t);
    const int64_t salt = (int64_t)0x5BD1E9955BD1E995ll; /* the second pass hashes differently */
    int nomem = 0;
    Py_BEGIN_ALLOW_THREADS
    uint64_t *bits = calloc(BITMAP_WORDS, sizeof(uint64_t));
    if (bits == NULL)
        nomem = 1;
    else {
        for (npy_intp i = 0; i < la; i++)
            bit_set(bits, a[i]);
        for (npy_intp i = 0; i < lb; i++)
            if (bit_test(bits, b[i]))
                b[nb++] = b[i];
        memset(bits, 0, BITMAP_WORDS * sizeof(uint64_t));
        for (npy_intp i = 0; i < nb; i++)
            bit_set(bits, b[i] ^ salt);
        for (npy_intp i = 0; i < la; i++)
            if (bit_test(bits, a[i] ^ salt))
                a[na++] = a[i];
        free(bits);
    }
    Py_END_ALLOW_THREADS
    if (nomem)
        return PyErr_NoMemory();
    return Py_BuildValue("nn", na, nb);
}

/* count_common(a, b) -> how many values two sorted, duplicate-free arrays share */
static PyObject *py_count_common(PyObject *self, PyObject *args)
{
    PyObject *a_o, *b_o;
    if (!PyArg_ParseTuple(args, "OO:count_common", &a_o, &b_o) || !check_array(a_o, NPY_INT64, 1, 0, "a")
        || !check_array(b_o, NPY_INT64, 1, 0, "b"))
        return NULL;
    npy_intp na = DIM(a_o, 0), nb = DIM(b_o, 0), i = 0, j = 0, c = 0;
    const int64_t *a = DATA(a_o, int64_t), *b = DATA(b_o, int64_t);
    Py_BEGIN_ALLOW_THREADS
    while (i < na && j < nb) {
        if (a[i] < b[j])
            i++;
        else if (a[i] > b[j])
            j++;
        else {
            c++;
            i++;
            j++;
        }
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromSsize_t(c);
}

/* ------------------------------------------------------------------------ */
/* Repair kernels: point insertion (push, walk), the sweep build and the
 * statistics of a repair that inserted points (ports of
 * delcheck._repair_kernels._push, walk, sweep, stats_in_place). */

/* _push(stack, sp, instack, H, fixed, e) -> sp */
static PyObject *py_push(PyObject *self, PyObject *args)
{
    PyObject *stack, *instack, *H, *fixed;
    Py_ssize_t sp, e;
    if (!PyArg_ParseTuple(args, "OnOOOn:_push", &stack, &sp, &instack, &H, &fixed, &e)
        || !check_array(stack, NPY_INT64, 1, 1, "stack") || !check_array(instack, NPY_UINT8, 1, 1, "instack")
        || !check_array(H, NPY_INT64, 1, 0, "H") || !check_array(fixed, NPY_UINT8, 1, 0, "fixed"))
        return NULL;
    npy_intp n3 = DIM(H, 0);
    if (e < 0 || e >= n3 || DIM(fixed, 0) < n3 || DIM(instack, 0) < n3 || sp < 0 || sp > DIM(stack, 0)) {
        PyErr_SetString(PyExc_ValueError, "_push: half-edge or stack position out of range");
        return NULL;
    }
    flips_t f = {NULL, DATA(H, int64_t), DATA(stack, int64_t), DATA(fixed, uint8_t), NULL,
                 DATA(instack, uint8_t), NULL, 0, 0};
    int64_t t = f.H[e];
    if (t >= n3) {
        PyErr_SetString(PyExc_ValueError, "_push: a twin out of range");
        return NULL;
    }
    int refused = t < 0 || f.fixed[e] != 0 || f.instack[e] != 0 || f.instack[t] != 0; /* (push_edge's tests) */
    if (!refused && sp >= DIM(stack, 0)) {
        PyErr_SetString(PyExc_ValueError, "_push: the stack is full");
        return NULL;
    }
    return PyLong_FromSsize_t(push_edge(&f, sp, e));
}

/* walk(T, H, px, py, t, qx, qy, seed, max_steps) -> (status, halfedge, seed)
 * (see delcheck._repair_kernels.walk) */
static PyObject *py_walk(PyObject *self, PyObject *args)
{
    PyObject *T_o, *H_o, *px_o, *py_o;
    long long t, seed, max_steps;
    double qx, qy;
    if (!PyArg_ParseTuple(args, "OOOOLddLL:walk", &T_o, &H_o, &px_o, &py_o, &t, &qx, &qy, &seed, &max_steps)
        || !check_array(T_o, NPY_INT64, 1, 0, "T") || !check_array(H_o, NPY_INT64, 1, 0, "H")
        || !check_array(px_o, NPY_FLOAT64, 1, 0, "px") || !check_array(py_o, NPY_FLOAT64, 1, 0, "py"))
        return NULL;
    npy_intp n3 = DIM(T_o, 0);
    if (DIM(H_o, 0) < n3 || DIM(py_o, 0) != DIM(px_o, 0) || t < 0 || 3 * t + 2 >= n3) {
        PyErr_SetString(PyExc_ValueError, "walk: arrays of the wrong shape or a triangle out of range");
        return NULL;
    }
    const int64_t *T = DATA(T_o, int64_t), *H = DATA(H_o, int64_t);
    const double *px = DATA(px_o, double), *py = DATA(py_o, double);
    int status = 4;
    int64_t found = -1;
    Py_BEGIN_ALLOW_THREADS
    int64_t came = -1;
    for (long long step = 0; step < max_steps; step++) {
        int64_t base = 3 * t;
        seed = (seed * 1103515245 + 12345) & 0x7FFFFFFF;
        int64_t r = (seed >> 16) % 3;
        int moved = 0, zeros = 0;
        int64_t zero_e = -1;
        for (int k = 0; k < 3; k++) {
            int64_t e = base + (r + k) % 3;
            if (e == came)
                continue;
            int64_t a = T[e], b = T[next_he(e)];
            int o = orient2d_exact_kernel(px[a], py[a], px[b], py[b], qx, qy);
            if (o == UNDECIDED) {
                status = 3;
                found = e;
                goto done;
            }
            if (o < 0) {
                int64_t tw = H[e];
                if (tw < 0) {
                    status = 2;
                    found = e;
                    goto done;
                }
                came = tw;
                t = tw / 3;
                moved = 1;
                break;
            }
            if (o == 0) {
                zeros++;
                zero_e = e;
            }
        }
        if (!moved) {
            status = zeros == 0 ? 0 : (zeros == 1 ? 1 : 5);
            found = zeros == 0 ? base : zero_e;
            goto done;
        }
    }
done:
    Py_END_ALLOW_THREADS
    return Py_BuildValue("iLL", status, (long long)found, seed);
}

/* sweep(order, px, py, T, H) -> triangles, -1 (an orientation undecided) or -2 (all collinear)
 * (see delcheck._repair_kernels.sweep) */
static PyObject *py_sweep(PyObject *self, PyObject *args)
{
    PyObject *order_o, *px_o, *py_o, *T_o, *H_o;
    if (!PyArg_ParseTuple(args, "OOOOO:sweep", &order_o, &px_o, &py_o, &T_o, &H_o)
        || !check_array(order_o, NPY_INT64, 1, 0, "order") || !check_array(px_o, NPY_FLOAT64, 1, 0, "px")
        || !check_array(py_o, NPY_FLOAT64, 1, 0, "py") || !check_array(T_o, NPY_INT64, 1, 1, "T")
        || !check_array(H_o, NPY_INT64, 1, 1, "H"))
        return NULL;
    npy_intp n = DIM(order_o, 0), nv = DIM(px_o, 0);
    const int64_t *order = DATA(order_o, int64_t);
    if (n < 2 || DIM(py_o, 0) != nv || DIM(T_o, 0) < 3 * (2 * n - 4) || DIM(H_o, 0) < 3 * (2 * n - 4)) {
        PyErr_SetString(PyExc_ValueError, "sweep: arrays of the wrong shape (T and H need room for 2 n triangles)");
        return NULL;
    }
    for (npy_intp i = 0; i < n; i++)
        if (order[i] < 0 || order[i] >= nv) {
            PyErr_SetString(PyExc_ValueError, "sweep: a point id out of range");
            return NULL;
        }
    int64_t *hnext = malloc(3 * (size_t)nv * sizeof(int64_t));
    if (hnext == NULL)
        return PyErr_NoMemory();
    int64_t *hprev = hnext + nv, *hedge = hnext + 2 * nv; /* hedge[v]: boundary half-edge v -> hnext[v] */
    const double *px = DATA(px_o, double), *py = DATA(py_o, double);
    int64_t *T = DATA(T_o, int64_t), *H = DATA(H_o, int64_t);
    int64_t m = 0;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp i = 0; i < 3 * nv; i++)
        hnext[i] = -1;
    int64_t a0 = order[0], a1 = order[1];
    npy_intp k = 2;
    int o = 0;
    while (k < n) {
        o = orient2d_exact_kernel(px[a0], py[a0], px[a1], py[a1], px[order[k]], py[order[k]]);
        if (o == UNDECIDED) {
            m = -1;
            goto done;
        }
        if (o != 0)
            break;
        k++;
    }
    if (k == n) {
        m = -2;
        goto done;
    }
    int64_t apex = order[k];
    /* fan from the apex over the collinear chain order[0..k-1] */
    for (npy_intp i = 0; i < k - 1; i++) {
        int64_t u = order[i], v = order[i + 1];
        T[3 * m] = o > 0 ? u : v;
        T[3 * m + 1] = o > 0 ? v : u;
        T[3 * m + 2] = apex;
        m++;
    }
    /* twins between consecutive fan triangles and the hull links */
    for (npy_intp i = 0; i + 1 < k - 1; i++) {
        int64_t base = 3 * i, nb = 3 * (i + 1);
        if (o > 0) {
            H[base + 1] = nb + 2;
            H[nb + 2] = base + 1;
        } else {
            H[base + 2] = nb + 1;
            H[nb + 1] = base + 2;
        }
    }
    if (o > 0) {
        for (npy_intp i = 0; i < k - 1; i++) {
            int64_t u = order[i];
            hnext[u] = order[i + 1];
            hedge[u] = 3 * i;
        }
        int64_t last = order[k - 1];
        hnext[last] = apex;
        hedge[last] = 3 * (k - 2) + 1;
        hnext[apex] = order[0];
        hedge[apex] = 2;
    } else {
        for (npy_intp i = 0; i < k - 1; i++) {
            int64_t v = order[i + 1];
            hnext[v] = order[i];
            hedge[v] = 3 * i;
        }
        int64_t first = order[0];
        hnext[first] = apex;
        hedge[first] = 1;
        hnext[apex] = order[k - 1];
        hedge[apex] = 3 * (k - 2) + 2;
    }
    for (npy_intp i = 0; i < k + 1; i++) {
        int64_t v = order[i];
        hprev[hnext[v]] = v;
    }
    int64_t qv = apex;
    for (npy_intp idx = k + 1; idx < n; idx++) {
        int64_t p = order[idx];
        /* forward from qv while the hull edge v -> hnext[v] sees p strictly */
        int64_t f = qv;
        for (;;) {
            int64_t w = hnext[f];
            int s = orient2d_exact_kernel(px[f], py[f], px[w], py[w], px[p], py[p]);
            if (s == UNDECIDED) {
                m = -1;
                goto done;
            }
            if (s >= 0)
                break;
            f = w;
        }
        int64_t bk = qv;
        for (;;) {
            int64_t w = hprev[bk];
            int s = orient2d_exact_kernel(px[w], py[w], px[bk], py[bk], px[p], py[p]);
            if (s == UNDECIDED) {
                m = -1;
                goto done;
            }
            if (s >= 0)
                break;
            bk = w;
        }
        /* visible chain bk -> ... -> f; one triangle (v, u, p) per edge u -> v */
        int64_t u = bk, prev_spoke = -1, first_in = -1; /* prev_spoke: half-edge p -> u of the previous triangle */
        while (u != f) {
            int64_t v = hnext[u], e = hedge[u], base = 3 * m;
            T[base] = v;
            T[base + 1] = u;
            T[base + 2] = p;
            H[base] = e;
            H[e] = base;
            if (prev_spoke >= 0) {
                H[base + 1] = prev_spoke;
                H[prev_spoke] = base + 1;
            } else
                first_in = base + 1;
            prev_spoke = base + 2;
            m++;
            if (u != bk) {
                hnext[u] = -1;
                hprev[u] = -1;
            }
            u = v;
        }
        hnext[bk] = p;
        hprev[p] = bk;
        hedge[bk] = first_in;
        hnext[p] = f;
        hprev[f] = p;
        hedge[p] = prev_spoke;
        qv = p;
    }
done:
    Py_END_ALLOW_THREADS
    free(hnext);
    return PyLong_FromLongLong(m);
}

static inline int64_t wrap_key3(int64_t lo, int64_t mid, int64_t hi, int64_t n)
{
    return (int64_t)(((uint64_t)lo * (uint64_t)n + (uint64_t)mid) * 31u + (uint64_t)hi);
}

/* stats_in_place(T, H, keep, tris_in, n) -> (source_triangles, edges_changed)
 * (see delcheck._repair_kernels.stats_in_place) */
static PyObject *py_stats_in_place(PyObject *self, PyObject *args)
{
    PyObject *T_o, *H_o, *keep_o, *tin_o;
    long long n;
    if (!PyArg_ParseTuple(args, "OOOOL:stats_in_place", &T_o, &H_o, &keep_o, &tin_o, &n)
        || !check_array(T_o, NPY_INT64, 1, 0, "T") || !check_array(H_o, NPY_INT64, 1, 0, "H")
        || !check_array(keep_o, NPY_BOOL, 1, 0, "keep") || !check_array(tin_o, NPY_INT64, 2, 0, "tris_in"))
        return NULL;
    npy_intp m = DIM(keep_o, 0), m_in = DIM(tin_o, 0);
    if (DIM(T_o, 0) < 3 * m || DIM(H_o, 0) < 3 * m || (m_in && DIM(tin_o, 1) != 3) || m_in > m) {
        PyErr_SetString(PyExc_ValueError, "stats_in_place: arrays of the wrong shape");
        return NULL;
    }
    const int64_t *T = DATA(T_o, int64_t), *H = DATA(H_o, int64_t), *tin = DATA(tin_o, int64_t);
    const npy_bool *keep = DATA(keep_o, npy_bool);
    npy_intp n_out = 0;
    for (npy_intp s = 0; s < m; s++)
        n_out += keep[s] != 0;
    PyObject *src_o = new_array(1, n_out, 0, NPY_INT64);
    if (src_o == NULL)
        return NULL;
    int64_t *src = DATA(src_o, int64_t), changed_edges = 0;
    int nomem = 0;
    Py_BEGIN_ALLOW_THREADS
    uint8_t *same = calloc((size_t)m + 1, 1);
    int64_t *tval = NULL, *ekey = NULL;
    int64_t n_changed = 0;
    if (same == NULL) {
        nomem = 1;
        goto done;
    }
    for (npy_intp s = 0; s < m_in; s++) {
        int64_t a = T[3 * s], b = T[3 * s + 1], c = T[3 * s + 2];
        int64_t x = tin[3 * s], y = tin[3 * s + 1], z = tin[3 * s + 2];
        same[s] = (a == x || a == y || a == z) && (b == x || b == y || b == z) && (c == x || c == y || c == z);
        n_changed += !same[s];
    }
    int64_t size = 16, esize = 16;
    while (size < 2 * n_changed + 16)
        size *= 2;
    while (esize < 4 * n_changed + 16) /* a triangulation has about 1.5 edges per triangle */
        esize *= 2;
    int64_t mask = size - 1, emask = esize - 1;
    tval = malloc((size_t)size * sizeof(int64_t)); /* input slot ids, keyed by their sorted vertex triple */
    ekey = malloc((size_t)esize * sizeof(int64_t));
    if (tval == NULL || ekey == NULL) {
        nomem = 1;
        goto done;
    }
    for (int64_t i = 0; i < size; i++)
        tval[i] = -1;
    for (int64_t i = 0; i < esize; i++)
        ekey[i] = -1;
    for (npy_intp s = 0; s < m_in; s++) {
        if (same[s])
            continue;
        int64_t lo, mid, hi;
        triple_key(tin[3 * s], tin[3 * s + 1], tin[3 * s + 2], &lo, &mid, &hi);
        int64_t i = hash_slot(wrap_key3(lo, mid, hi, n), mask);
        while (tval[i] >= 0)
            i = (i + 1) & mask;
        tval[i] = s;
        for (int k = 0; k < 3; k++) {
            int64_t u = tin[3 * s + k], v = tin[3 * s + (k + 1) % 3];
            int64_t key = (u < v ? u : v) * (int64_t)n + (u < v ? v : u);
            int64_t j = hash_slot(key, emask);
            while (ekey[j] >= 0 && ekey[j] != key)
                j = (j + 1) & emask;
            ekey[j] = key;
        }
    }
    for (npy_intp i = 0; i < n_out; i++)
        src[i] = -1;
    npy_intp r = 0;
    for (npy_intp s = 0; s < m; s++) {
        if (!keep[s])
            continue;
        if (s < m_in && same[s]) {
            src[r++] = s;
            continue;
        }
        int64_t lo, mid, hi;
        triple_key(T[3 * s], T[3 * s + 1], T[3 * s + 2], &lo, &mid, &hi);
        int64_t i = hash_slot(wrap_key3(lo, mid, hi, n), mask);
        while (tval[i] >= 0) {
            int64_t t = tval[i], xl, xm, xh;
            triple_key(tin[3 * t], tin[3 * t + 1], tin[3 * t + 2], &xl, &xm, &xh);
            if (xl == lo && xh == hi && xm == mid && (src[r] < 0 || t < src[r]))
                src[r] = t;
            i = (i + 1) & mask;
        }
        r++;
        for (int64_t x = 3 * s; x < 3 * s + 3; x++) {
            int64_t y = H[x];
            if (y >= 0) {
                int64_t ty = y / 3;
                if (ty < m_in && same[ty])
                    continue; /* shared with an unchanged input triangle */
                if (ty < m && keep[ty] && y < x)
                    continue; /* counted from its twin */
            }
            int64_t u = T[x], v = T[next_he(x)];
            int64_t key = (u < v ? u : v) * (int64_t)n + (u < v ? v : u);
            int64_t j = hash_slot(key, emask);
            int found = 0;
            while (ekey[j] >= 0) {
                if (ekey[j] == key) {
                    found = 1;
                    break;
                }
                j = (j + 1) & emask;
            }
            if (!found)
                changed_edges++;
        }
    }
done:
    free(same);
    free(tval);
    free(ekey);
    Py_END_ALLOW_THREADS
    if (nomem) {
        Py_DECREF(src_o);
        return PyErr_NoMemory();
    }
    return Py_BuildValue("NL", src_o, (long long)changed_edges);
}

/* ------------------------------------------------------------------------ */
/* The module */

static PyMethodDef core_methods[] = {
    {"orient2d", py_orient2d, METH_VARARGS,
     "orient2d(ax, ay, bx, by, cx, cy) -> int: +1 ccw, -1 cw, 0 collinear, or UNDECIDED."},
    {"incircle", py_incircle, METH_VARARGS,
     "incircle(ax, ay, bx, by, cx, cy, dx, dy) -> int: +1 inside, -1 outside, 0 cocircular, or UNDECIDED."},
    {"orient2d_rows", py_orient2d_rows, METH_VARARGS,
     "orient2d_rows(a, b, c, out, stage=0) -> number of UNDECIDED rows (stage 1: the exact stage alone)."},
    {"incircle_rows", py_incircle_rows, METH_VARARGS,
     "incircle_rows(a, b, c, d, out, stage=0) -> number of UNDECIDED rows (stage 1: the exact stage alone)."},
    {"plain_range", py_plain_range, METH_VARARGS,
     "plain_range(xy) -> bool: every coordinate 0 or of magnitude within [PLAIN_LO, PLAIN_HI]."},
    {"check_part", py_check_part, METH_VARARGS, "One part of one step of the check (see delcheck._fastcheck)."},
    {"scan", py_scan, METH_VARARGS, "scan(points, source, triangles, used, copy) -> flags (see delcheck._fastcheck)."},
    {"hull_candidates", py_hull_candidates, METH_VARARGS,
     "hull_candidates(points, cos, sin, outside) -> polygon size, or -1 (see delcheck._fastcheck)."},
    {"parse_floats", py_parse_floats, METH_VARARGS,
     "parse_floats(text, out): the tokens of text as float() parses them, into out; their count, or -1."},
    {"count_tokens", py_count_tokens, METH_VARARGS,
     "count_tokens(a, starts, out): tokens beginning in each segment (see delcheck.formats.tokens_per_segment)."},
    {"ply_walk", py_ply_walk, METH_VARARGS,
     "ply_walk(buf, at, n, cs, big, isz, offsets, counts) -> complete rows (see delcheck.formats.ply)."},
    {"lawson", py_lawson, METH_VARARGS, "The Lawson flip loop (see delcheck._repair_kernels.lawson)."},
    {"lawson_region", py_lawson_region, METH_VARARGS,
     "The Lawson loop on a range of triangles (see delcheck._repair_kernels.lawson_region)."},
    {"seed_deferred", py_seed_deferred, METH_VARARGS,
     "Queue the regions' deferred edges (see delcheck._repair_kernels.seed_deferred)."},
    {"edge_flags", py_edge_flags, METH_VARARGS, "edge_flags(h_in, signs) -> flags (see delcheck._repair_kernels)."},
    {"flip_stats", py_flip_stats, METH_VARARGS,
     "Statistics after flips only (see delcheck._repair_kernels.flip_stats)."},
    {"check_flipped", py_check_flipped, METH_VARARGS,
     "Exact check of a flipped result (see delcheck._repair_kernels.check_flipped)."},
    {"insertion_order", py_insertion_order, METH_VARARGS,
     "insertion_order(px, py, ids) -> ids in a biased randomized Hilbert order (see delcheck._repair_kernels)."},
    {"rebuild", py_rebuild, METH_VARARGS,
     "rebuild(px, py, ids, cancel, index) -> (T, H, m, order, q, status, degenerate) (see delcheck._repair_kernels)."},
    {"finish", py_finish, METH_VARARGS, "finish(T, H, m, order, n) -> (triangles, edge_keys)."},
    {"reconcile", py_reconcile, METH_VARARGS, "reconcile(T, H, m, q, us, vs) -> (status, flips)."},
    {"rebuild_stats", py_rebuild_stats, METH_VARARGS, "rebuild_stats(tri, tris_in, flags, out, src)."},
    {"input_edge_keys", py_input_edge_keys, METH_VARARGS, "input_edge_keys(tris_in, flags, n, ikeys) -> count."},
    {"sorted_difference", py_sorted_difference, METH_VARARGS, "sorted_difference(a, b) -> a's values not in b."},
    {"shared_candidates", py_shared_candidates, METH_VARARGS, "shared_candidates(a, b) -> (na, nb)."},
    {"count_common", py_count_common, METH_VARARGS, "count_common(a, b) -> values shared by two sorted arrays."},
    {"_push", py_push, METH_VARARGS, "_push(stack, sp, instack, H, fixed, e) -> sp (see delcheck._repair_kernels)."},
    {"walk", py_walk, METH_VARARGS, "walk(T, H, px, py, t, qx, qy, seed, max_steps) -> (status, halfedge, seed)."},
    {"sweep", py_sweep, METH_VARARGS, "sweep(order, px, py, T, H) -> triangles, -1 (undecided) or -2 (collinear)."},
    {"stats_in_place", py_stats_in_place, METH_VARARGS,
     "stats_in_place(T, H, keep, tris_in, n) -> (source_triangles, edges_changed)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "_core", "delcheck's compiled kernels (see _core.c).", -1, core_methods,
};

PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    PyObject *m = PyModule_Create(&core_module);
    if (m == NULL)
        return NULL;
    struct {
        const char *name;
        double value;
    } doubles[] = {
        {"CCW_ERRBOUND_A", CCW_ERRBOUND_A}, {"ICC_ERRBOUND_A", ICC_ERRBOUND_A},
        {"ORIENT_LO", ORIENT_LO},           {"ORIENT_HI", ORIENT_HI},
        {"INCIRCLE_LO", INCIRCLE_LO},       {"INCIRCLE_HI", INCIRCLE_HI},
        {"PLAIN_LO", PLAIN_LO},             {"PLAIN_HI", PLAIN_HI},
        {"ORIENT_QUICK_LO", ORIENT_QUICK_LO}, {"ORIENT_QUICK_HI", ORIENT_QUICK_HI},
        {"INCIRCLE_QUICK_LO", INCIRCLE_QUICK_LO}, {"INCIRCLE_QUICK_HI", INCIRCLE_QUICK_HI},
    };
    for (size_t i = 0; i < sizeof doubles / sizeof doubles[0]; i++)
        if (PyModule_AddObject(m, doubles[i].name, PyFloat_FromDouble(doubles[i].value)) < 0)
            goto fail;
    struct {
        const char *name;
        long value;
    } ints[] = {
        {"UNDECIDED", UNDECIDED},     {"NONFINITE", NONFINITE},
        {"OUT_OF_RANGE", OUT_OF_RANGE}, {"REPEATED", REPEATED},
        {"PLAIN", PLAIN},             {"STEP_ORIENT", STEP_ORIENT},
        {"STEP_COUNT", STEP_COUNT},   {"STEP_ORIENT_COUNT", STEP_ORIENT_COUNT},
        {"STEP_OFFSETS", STEP_OFFSETS}, {"STEP_SCATTER", STEP_SCATTER},
        {"STEP_MATCH", STEP_MATCH},   {"STEP_INCIRCLE", STEP_INCIRCLE},
        {"MAX_PACKED_VERTEX", MAX_PACKED_VERTEX}, {"ORIENT_TMIN", ORIENT_TMIN},
        {"ORIENT_EMAX", ORIENT_EMAX}, {"INCIRCLE_TMIN", INCIRCLE_TMIN},
        {"INCIRCLE_EMAX", INCIRCLE_EMAX}, {"MAX_DIRECTIONS", MAX_DIRECTIONS},
        {"SP", CTL_SP}, {"FLIPS", CTL_FLIPS}, {"NREMOVED", CTL_NREMOVED}, {"SEED", CTL_SEED},
        {"M3", CTL_M3}, {"LIMIT", CTL_LIMIT}, {"SP0", CTL_SP0}, {"STATUS", CTL_STATUS},
        {"LOWWATER", CTL_LOWWATER}, {"PROBE", CTL_PROBE}, {"TRACK", CTL_TRACK}, {"CTL_SIZE", CTL_SIZE},
        {"SEED_NONE", SEED_NONE}, {"SEED_ALL", SEED_ALL}, {"SEED_SIGNS", SEED_SIGNS},
        {"DONE", LAWSON_DONE}, {"OVER_LIMIT", LAWSON_OVER_LIMIT},
        {"CHECK_OK", CHECK_OK}, {"CHECK_WRONG", CHECK_WRONG}, {"CHECK_UNSURE", CHECK_UNSURE},
        {"BUILD_OK", BUILD_OK}, {"BUILD_UNDECIDED", BUILD_UNDECIDED}, {"BUILD_COLLINEAR", BUILD_COLLINEAR},
        {"BUILD_STUCK", BUILD_STUCK}, {"BUILD_DUPLICATE", BUILD_DUPLICATE}, {"BUILD_CANCELLED", BUILD_CANCELLED},
    };
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++)
        if (PyModule_AddIntConstant(m, ints[i].name, ints[i].value) < 0)
            goto fail;
    if (PyModule_AddObject(m, "MAX_PACKED_HALFEDGE", PyLong_FromLongLong(MAX_PACKED_HALFEDGE)) < 0)
        goto fail;
    return m;
fail:
    Py_DECREF(m);
    return NULL;
}
