"""What a repair changed: which output triangles are input triangles, and how many edges are new.

Edges are compared by their undirected keys ``min * n + max`` (int64).
"""

from __future__ import annotations

import numpy as np

from .kernels import kernels
from .result import Stats
from .work import Work


def sorted_unique(keys: np.ndarray) -> np.ndarray:
    """``np.unique`` by sorting (faster than numpy's hash-based unique on int64)."""
    k = np.sort(keys)
    return k[np.r_[True, k[1:] != k[:-1]]] if len(k) else k


def member(keys: np.ndarray, sorted_set: np.ndarray) -> np.ndarray:
    """``np.isin(keys, sorted_set)`` for a sorted, duplicate-free ``sorted_set``."""
    if len(sorted_set) == 0:
        return np.zeros(len(keys), dtype=bool)
    i = np.minimum(np.searchsorted(sorted_set, keys), len(sorted_set) - 1)
    return sorted_set[i] == keys


def sort3(tris: np.ndarray) -> np.ndarray:
    """Each row of an (m, 3) integer array sorted ascending (a sorting network, no per-row sort)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    lo = np.minimum(np.minimum(a, b), c)
    hi = np.maximum(np.maximum(a, b), c)
    return np.stack([lo, a + b + c - lo - hi, hi], axis=1)


def halfedge_keys(tris: np.ndarray, n: int) -> np.ndarray:
    """The undirected key of each half-edge of ``tris`` (m, 3), in half-edge order."""
    a = tris.reshape(-1)
    b = tris[:, [1, 2, 0]].reshape(-1)
    return np.minimum(a, b) * np.int64(max(n, 1)) + np.maximum(a, b)


def common_count(a: np.ndarray, b: np.ndarray) -> int:
    """How many values two duplicate-free arrays share (one sort, no random access)."""
    if len(a) == 0 or len(b) == 0:
        return 0
    c = np.sort(np.concatenate([a, b]))
    return int(np.count_nonzero(c[1:] == c[:-1]))


def source_map(out: np.ndarray, inp: np.ndarray) -> np.ndarray:
    """For each row of ``out``, the first row of ``inp`` with the same vertex set, or -1."""
    src = np.full(len(out), -1, dtype=np.int64)
    if len(out) == 0 or len(inp) == 0:
        return src
    allr = sort3(np.vstack([inp, out]))
    n = int(allr.max()) + 1
    if n < (1 << 21):
        key = (allr[:, 0] * n + allr[:, 1]) * n + allr[:, 2]
        order = np.argsort(key)
        sk = key[order]
        new = np.r_[True, sk[1:] != sk[:-1]]
    else:
        order = np.lexsort((allr[:, 2], allr[:, 1], allr[:, 0]))
        srt = allr[order]
        new = np.r_[True, (srt[1:] != srt[:-1]).any(axis=1)]
    first = np.minimum.reduceat(order, np.flatnonzero(new))  # the smallest row index of each group
    rows = np.empty(len(allr), dtype=np.int64)
    rows[order] = first[np.cumsum(new) - 1]
    r = rows[len(inp) :]
    hit = r < len(inp)
    src[hit] = r[hit]
    return src


def stats_in_place(w: Work, keep: np.ndarray, tris_in: np.ndarray, n: int) -> Stats:
    """The statistics when input triangles kept their slots (and others were added)."""
    src, changed = kernels().stats_in_place(
        w.T, w.H, np.ascontiguousarray(keep), np.ascontiguousarray(tris_in, np.int64), np.int64(max(n, 1))
    )
    return Stats(src, int(changed))


def flip_stats(w: Work, tris_in: np.ndarray, n: int) -> Stats:
    """The statistics of a result flips alone made, from the input edges they removed (:meth:`Work.start_tracking`)."""
    # The flip loop is done: its queue flags (all 0 again) and its stack are free to hold the
    # results (fresh arrays of this size cost page faults).
    src = w.stack[: w.m]
    changed = kernels().flip_stats(
        w.T,
        w.H,
        w.made,
        w.m,
        np.ascontiguousarray(tris_in, dtype=np.int64),
        w.removed,
        w.ctl[w.rk.NREMOVED],
        np.int64(max(n, 1)),
        w.instack[: 3 * w.m],
        src,
    )
    return Stats(src, int(changed))


def rebuilt_stats(w: Work, out: np.ndarray, tris_in: np.ndarray, vertex_map: np.ndarray, n: int) -> Stats:
    """The statistics of a result built from the points alone (``out``, the kept triangles of ``w``).

    The input may be invalid (that is why it was rebuilt): rows with a vertex
    outside ``[0, n)`` match nothing, and merged vertices are compared as the
    vertex they stand for.
    """
    valid_rows = np.flatnonzero(((tris_in >= 0) & (tris_in < n)).all(axis=1))
    mapped_in = vertex_map[tris_in[valid_rows]]
    src = source_map(out, mapped_in)
    source = np.where(src >= 0, valid_rows[np.maximum(src, 0)], -1) if len(valid_rows) else src
    if len(mapped_in):
        new_keys = sorted_unique(halfedge_keys(out, n))
        old_keys = sorted_unique(halfedge_keys(mapped_in, n))
        return Stats(source, len(new_keys) - common_count(new_keys, old_keys))
    if w.edges is not None:  # every edge is new
        return Stats(source, w.edges)
    # Every edge is new: (3 m + boundary edges) / 2.
    return Stats(source, (3 * w.m + int(np.count_nonzero(w.H[: 3 * w.m] < 0))) // 2)
