/* delcheck._core: the incremental Delaunay build and the kernels that read its
 * triangles (delcheck._repair_kernels.delaunay_build, finish, reconcile),
 * once per index type: _core.c includes this file with IDX int32_t / SFX _32
 * and IDX int64_t / SFX _64 (the build's triangle arrays are int32 when they fit,
 * for speed). */

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define QX(v) (q[2 * (v)])
#define QY(v) (q[2 * (v) + 1])

/* Is p in conflict with the ghost triangle whose finite edge is x -> y? 1, 0 or UNDECIDED */
static inline int CAT(ghost_conflict, SFX)(const double *q, IDX x, IDX y, IDX p)
{
    int o = orient2d_exact_kernel(QX(x), QY(x), QX(y), QY(y), QX(p), QY(p));
    if (o == UNDECIDED)
        return UNDECIDED;
    if (o > 0)
        return 1;
    if (o < 0)
        return 0;
    if (QX(x) != QX(y)) {
        double lo = QX(x) < QX(y) ? QX(x) : QX(y), hi = QX(x) > QX(y) ? QX(x) : QX(y);
        return lo < QX(p) && QX(p) < hi ? 1 : 0;
    }
    double lo = QY(x) < QY(y) ? QY(x) : QY(y), hi = QY(x) > QY(y) ? QY(x) : QY(y);
    return lo < QY(p) && QY(p) < hi ? 1 : 0;
}

/* Bowyer-Watson insertion of the points q (k, 2) in their order, into T / H (3 * cap each, cap = 2k + 8);
 * scratch: mark, cavity, stack (cap), start_tri (k + 1), bu, bv, btw (cap + 2). Sets *m_out,
 * *degenerate; returns the status (see delaunay_build). */
static int CAT(delaunay_build, SFX)(const double *q, int64_t k, const volatile int64_t *cancel, IDX *T, IDX *H,
                                    IDX *mark, IDX *start_tri, IDX *cavity, IDX *stack, IDX *bu, IDX *bv, IDX *btw,
                                    int64_t *m_out, int *degenerate_out)
{
    IDX g = (IDX)k; /* the ghost vertex */
    int64_t cap = 2 * k + 8;
    int degenerate = 0;
    *m_out = 0;
    *degenerate_out = 0;
    if (k < 3)
        return BUILD_COLLINEAR;
    int64_t third = -1;
    int o = 0;
    for (int64_t r = 2; r < k; r++) {
        o = orient2d_exact_kernel(QX(0), QY(0), QX(1), QY(1), QX(r), QY(r));
        if (o == UNDECIDED)
            return BUILD_UNDECIDED;
        if (o != 0) {
            third = r;
            break;
        }
    }
    if (third < 0)
        return BUILD_COLLINEAR;
    IDX a = o > 0 ? 0 : 1, b = o > 0 ? 1 : 0, c = (IDX)third;
    T[0] = a;
    T[1] = b;
    T[2] = c;
    for (int i = 0; i < 3; i++) {
        IDX u = T[i], v = T[next_he(i)];
        int64_t s = 3 * (1 + i);
        T[s] = v;
        T[s + 1] = u;
        T[s + 2] = g;
        H[i] = (IDX)s;
        H[s] = (IDX)i;
    }
    for (int i = 0; i < 3; i++) {
        int64_t s = 3 * (1 + i), prev = 3 * (1 + (i + 2) % 3);
        H[s + 1] = (IDX)(prev + 2);
        H[prev + 2] = (IDX)(s + 1);
    }
    memset(mark, 0, (size_t)cap * sizeof(IDX));
    int64_t m = 4;
    IDX start = 0;
    IDX stamp = 0;
    int status = BUILD_OK;
    if (cancel[0] != 0) {
        status = BUILD_CANCELLED;
        goto out;
    }
    for (int64_t r = 2; r < k; r++) {
        if (r == third)
            continue;
        if ((r & 4095) == 0 && cancel[0] != 0) {
            status = BUILD_CANCELLED;
            goto out;
        }
        IDX p = (IDX)r;
        double pxr = QX(p), pyr = QY(p);
        /* locate: a visibility walk through real triangles */
        int64_t t = start, came = -1, steps = 0, located = -1;
        while (located < 0) {
            steps++;
            if (steps > 4 * m + 100) {
                status = BUILD_STUCK;
                goto out;
            }
            int64_t base = 3 * t;
            int moved = 0;
            for (int j = 0; j < 3; j++) {
                int64_t e = base + (j + steps) % 3;
                if (e == came)
                    continue;
                IDX u = T[e], v = T[next_he(e)];
                int oo = orient2d_exact_kernel(QX(u), QY(u), QX(v), QY(v), pxr, pyr);
                if (oo == UNDECIDED) {
                    status = BUILD_UNDECIDED;
                    goto out;
                }
                if (oo < 0) {
                    int64_t tw = H[e];
                    t = tw / 3;
                    came = tw;
                    moved = 1;
                    break;
                }
            }
            if (!moved) {
                located = t;
                for (int j = 0; j < 3; j++) {
                    IDX u = T[3 * t + j];
                    if (QX(u) == pxr && QY(u) == pyr) {
                        status = BUILD_DUPLICATE;
                        goto out;
                    }
                }
            } else if (T[3 * t] == g || T[3 * t + 1] == g || T[3 * t + 2] == g)
                located = t; /* stepped over the hull: p is outside, in conflict with this ghost */
        }
        /* the conflict region, by a search from the located triangle */
        stamp++;
        mark[located] = stamp;
        stack[0] = (IDX)located;
        int64_t sp = 1, nc = 0, nb = 0;
        while (sp > 0) {
            IDX tt = stack[--sp];
            cavity[nc++] = tt;
            for (int j = 0; j < 3; j++) {
                int64_t e = 3 * (int64_t)tt + j;
                IDX tw = H[e];
                IDX w = tw / 3;
                IDX mk = mark[w];
                if (mk == stamp)
                    continue;
                int inside = 0;
                if (mk != -stamp) {
                    IDX x0 = T[3 * (int64_t)w], x1 = T[3 * (int64_t)w + 1], x2 = T[3 * (int64_t)w + 2];
                    if (x2 == g)
                        inside = CAT(ghost_conflict, SFX)(q, x0, x1, p);
                    else if (x0 == g)
                        inside = CAT(ghost_conflict, SFX)(q, x1, x2, p);
                    else if (x1 == g)
                        inside = CAT(ghost_conflict, SFX)(q, x2, x0, p);
                    else {
                        inside = incircle_exact_kernel(QX(x0), QY(x0), QX(x1), QY(x1), QX(x2), QY(x2), pxr, pyr);
                        if (inside == 0)
                            degenerate = 1;
                    }
                    if (inside == UNDECIDED) {
                        status = BUILD_UNDECIDED;
                        goto out;
                    }
                }
                if (inside > 0) {
                    mark[w] = stamp;
                    stack[sp++] = w;
                } else {
                    mark[w] = -stamp;
                    bu[nb] = T[e];
                    bv[nb] = T[next_he(e)];
                    btw[nb] = tw;
                    nb++;
                }
            }
        }
        /* join the boundary of the region to p: nb = nc + 2 new triangles */
        if (m + 2 > cap) {
            status = BUILD_STUCK;
            goto out;
        }
        for (int64_t i = 0; i < nb; i++) {
            int64_t s = i < nc ? (int64_t)cavity[i] : m + (i - nc);
            mark[s] = 0;
            int64_t base = 3 * s;
            IDX u = bu[i];
            T[base] = u;
            T[base + 1] = bv[i];
            T[base + 2] = p;
            IDX tw = btw[i];
            H[base] = tw;
            H[tw] = (IDX)base;
            start_tri[u] = (IDX)base;
        }
        m += 2;
        for (int64_t i = 0; i < nb; i++) {
            int64_t s = i < nc ? (int64_t)cavity[i] : m - 2 + (i - nc);
            int64_t base = 3 * s;
            IDX f = start_tri[bv[i]];
            H[base + 1] = f + 2;
            H[f + 2] = (IDX)(base + 1);
            if (bu[i] != g && bv[i] != g)
                start = (IDX)s;
        }
    }
out:
    *m_out = m;
    *degenerate_out = degenerate;
    return status;
}

/* finish: the triangles of a build in the original ids (ghosts dropped), and the key of each edge once;
 * returns the number of triangles, *nk the number of keys */
static int64_t CAT(finish_build, SFX)(const IDX *T, int64_t m, const int64_t *order, int64_t k, int64_t n,
                                      int64_t *tri, int64_t *keys, int64_t *nk_out)
{
    int64_t r = 0, nk = 0;
    for (int64_t t = 0; t < m; t++) {
        int64_t a = T[3 * t], b = T[3 * t + 1], c = T[3 * t + 2];
        if (a == k || b == k || c == k) {
            /* a ghost (x, y, k): its hull edge's real half-edge y -> x gave the
             * key when order[y] < order[x]; give it here otherwise */
            int64_t x, y;
            if (a == k) {
                x = b;
                y = c;
            } else if (b == k) {
                x = c;
                y = a;
            } else {
                x = a;
                y = b;
            }
            int64_t ox = order[x], oy = order[y];
            if (ox < oy)
                keys[nk++] = ox * n + oy;
            continue;
        }
        int64_t oa = order[a], ob = order[b], oc = order[c];
        tri[3 * r] = oa;
        tri[3 * r + 1] = ob;
        tri[3 * r + 2] = oc;
        r++;
        if (oa < ob)
            keys[nk++] = oa * n + ob;
        if (ob < oc)
            keys[nk++] = ob * n + oc;
        if (oc < oa)
            keys[nk++] = oc * n + oa;
    }
    *nk_out = nk;
    return r;
}

/* reconcile (see delcheck._repair_kernels.reconcile); vh, degree: k + 1 each. Returns the status. */
static int CAT(reconcile_build, SFX)(IDX *T, IDX *H, int64_t m, const double *q, int64_t k, const int64_t *us,
                                     const int64_t *vs, int64_t nuv, int64_t *vh, int64_t *degree,
                                     int64_t *flips_out)
{
    int64_t g = k;
    for (int64_t v = 0; v <= k; v++) {
        vh[v] = -1;
        degree[v] = 0;
    }
    for (int64_t e = 0; e < 3 * m; e++) {
        vh[T[e]] = e;
        degree[T[e]]++;
    }
    int64_t budget = 64 * m, flips = 0;
    int status = BUILD_OK;
    for (int64_t i = 0; i < nuv; i++) {
        int64_t u = us[i], v = vs[i];
        if (degree[v] < degree[u]) {
            int64_t x = u;
            u = v;
            v = x;
        }
        for (;;) {
            /* the triangle (u, a, b) around u whose wedge holds the direction to v */
            int64_t e0 = vh[u], e = e0, found = -1;
            int present = 0;
            for (int64_t it = 0; it < 3 * m; it++) {
                int64_t a = T[next_he(e)], b = T[prev_he(e)];
                if (a == v || b == v) {
                    present = 1;
                    break;
                }
                if (a != g && b != g) {
                    int o1 = orient2d_exact_kernel(QX(u), QY(u), QX(a), QY(a), QX(v), QY(v));
                    int o2 = orient2d_exact_kernel(QX(u), QY(u), QX(b), QY(b), QX(v), QY(v));
                    if (o1 == UNDECIDED || o2 == UNDECIDED) {
                        status = BUILD_UNDECIDED;
                        goto out;
                    }
                    if (o1 > 0 && o2 < 0) {
                        found = e;
                        break;
                    }
                }
                e = H[prev_he(e)]; /* u -> b: the next triangle counterclockwise */
                budget--;
                if (e == e0 || budget < 0)
                    break;
            }
            if (budget < 0) {
                status = BUILD_STUCK;
                goto out;
            }
            if (present || found < 0)
                break;
            int64_t x = next_he(found); /* a -> b, crossed by u -> v */
            int64_t tw = H[x];
            int64_t c = T[prev_he(tw)];
            if (c == g)
                break;
            int64_t a = T[x], b = T[next_he(x)];
            int s = incircle_exact_kernel(QX(u), QY(u), QX(a), QY(a), QX(b), QY(b), QX(c), QY(c));
            if (s == UNDECIDED) {
                status = BUILD_UNDECIDED;
                goto out;
            }
            if (s != 0)
                break; /* a strictly Delaunay edge in the way: u - v is not a Delaunay edge */
            /* flip a - b into u - c: triangles (c, b, u) in x's slot, (u, a, c) in tw's */
            int64_t al = next_he(x), ar = prev_he(x), br = next_he(tw), bl = prev_he(tw);
            T[x] = (IDX)c;
            T[tw] = (IDX)u;
            int64_t hbl = H[bl], har = H[ar];
            H[x] = (IDX)hbl;
            H[hbl] = (IDX)x;
            H[tw] = (IDX)har;
            H[har] = (IDX)tw;
            H[ar] = (IDX)bl;
            H[bl] = (IDX)ar;
            vh[a] = br;
            vh[b] = al;
            vh[u] = ar;
            vh[c] = bl;
            degree[a]--;
            degree[b]--;
            degree[u]++;
            degree[c]++;
            flips++;
            if (c == v)
                break;
        }
    }
out:
    *flips_out = flips;
    return status;
}

#undef QX
#undef QY
