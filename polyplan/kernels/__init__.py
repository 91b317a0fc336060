"""The compiled kernels every search shares: numba functions over arrays, no Python objects.

* :mod:`~polyplan.kernels.heap`: the one open list (an array heap; ``f`` equal within
  rounding is a tie, broken towards the larger ``g``);
* :mod:`~polyplan.kernels.csr`: graphs as CSR arrays and the best-first search over a base
  graph plus a query's overlay;
* :mod:`~polyplan.kernels.segments`: the exact segment-blocking predicate over a grid of
  boundary edges (:class:`~polyplan.kernels.segments.SegmentArrays`);
* :mod:`~polyplan.kernels.visibility`: which corners a point sees and which corner pairs
  see each other (:class:`~polyplan.kernels.visibility.RingArrays`);
* :mod:`~polyplan.kernels.shadow_scan`: the shadow-casting scan that lists what a point or
  corner sees (Minimal Construct's joins, the visibility graph's build);
* :mod:`~polyplan.kernels.geometry`: small predicates (the tangent test);
* :mod:`~polyplan.kernels.arrays`: growable arrays in compiled loops (:func:`append`,
  :func:`grown`).

Kernels return status codes (:data:`polyplan.core.SOLVED_CODE`, ...), never enums; a
planner maps them with :meth:`polyplan.Status.from_code`. Documented for planner authors.
"""
