"""Repair: turn a triangulation into the Delaunay (or constrained Delaunay) one.

The public names are :func:`delcheck.repair` and :class:`delcheck.RepairResult`
(and :func:`delcheck.repair_file`, in :mod:`delcheck.files`, for paths); this
package is their implementation. The repair is *star-based* and minimal: it
starts from the input and only changes what the exact check says is wrong.

1. **Cover the convex hull** (default mode, :func:`.steps.fill_hull`).
   Boundary "ears" are closed: two consecutive boundary half-edges
   ``a -> b -> c`` that turn right get the triangle ``(a, c, b)`` when no
   other boundary vertex lies in it. When no right turn is left, the outer
   loop is the convex hull and holes are closed.
2. **Lawson flips**, in a compiled loop (:meth:`.work.Work.lawson`): every
   interior edge is tested with the exact in-circle kernel (on large meshes
   only the edges the validation's check found failing are queued: the
   others are locally Delaunay already); an edge is flipped only when
   ``incircle > 0`` strictly, and the four outer edges of the flipped
   quadrilateral are pushed back onto the stack. Cocircular edges are never
   flipped, so there is no cycling, and no edge that is a Delaunay edge of
   the points (one with an empty circle) is ever flipped: every such input
   edge is kept, in every order of flips. Each flip strictly lowers the
   lifted-paraboloid volume, so the loop terminates.
3. **Insert unused points** (:func:`.steps.insert_points`): locate each by a
   walk with exact orientation tests, split its triangle (or the edge it
   lies on), or, outside the hull, join it to every hull edge it sees; then
   legalize with the same flip loop.

A large mesh that needs only flips but is far from Delaunay (:mod:`.far`:
most of its triangles very obtuse and many edges failing, or more flips
foreseen than :data:`.far.FAR_FLIPS_PER_VERTEX` per vertex) is instead
rebuilt from its points by incremental insertion (the ``rebuild`` kernel),
possibly in a second thread while it is validated, and its triangles that
are input triangles go to their input slots (:func:`.rebuild.place_rebuilt`).
When the insertion met no four cocircular points, the Delaunay triangulation
is unique: the result is exactly what the flips would reach. Otherwise every
input edge that is a Delaunay edge (a chord of a cocircular polygon) is
brought in by flipping cocircular edges (the ``reconcile`` kernel), so that,
as with the flips, every input edge with an empty circle is kept.

With ``mode="constrained"`` boundary edges and ``lines`` are never flipped,
and the result is the constrained Delaunay triangulation of the input's own
domain. With no triangles, or ``rebuild=True``, the triangulation is built
from the points alone (:func:`.rebuild.build`).

Before returning, the result is re-verified exactly and independently of how
it was made (:mod:`.selfcheck`); if it is not (constrained) Delaunay,
:class:`~delcheck.errors.InternalError` is raised: a wrong result is never
returned. :func:`delcheck.repair_file` writes the output meanwhile, under a
temporary name, and renames it over the target only once the check has passed.

The modules, in the order a repair uses them: :mod:`.driver` (the entry
point), :mod:`.far` and :mod:`.cpu` (the far-path hints, the second thread),
:mod:`.inplace` (fill, flip, insert), :mod:`.steps`, :mod:`.rebuild`,
:mod:`.work` (the working arrays and the flip loop) over :mod:`.kernels`,
:mod:`.stats`, :mod:`.selfcheck`; :mod:`.result` holds the types they pass.
"""

from __future__ import annotations

from .driver import repair
from .result import MODES, RepairResult

__all__ = ["repair", "RepairResult", "MODES"]
