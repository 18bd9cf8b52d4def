"""Polytope helpers on numpy data, over tubesynth's polytope algebra (nothing is reimplemented).

A polytope is given either as a pair ``(A, b)``, the set ``{x : A x <= b}``, or as a vertex
array ``V`` with one point per row (its convex hull). Results come in the first argument's
representation, except for :func:`convert`, which swaps it.
"""

from . import _native

__all__ = ["convert", "minkowski", "pontryagin", "support"]


def convert(p):
    """H -> V or V -> H: ``(A, b)`` gives the vertex array; a vertex array gives a minimal
    ``(A, b)`` (a lower-dimensional set's equalities as pairs of opposite rows)."""
    return _native.polytope_convert(p)


def minkowski(p, q):
    """The Minkowski sum P + Q, in P's representation."""
    return _native.polytope_minkowski(p, q)


def pontryagin(p, q):
    """The Pontryagin difference P - Q = {x : x + Q in P}, in P's representation."""
    return _native.polytope_pontryagin(p, q)


def support(p, d):
    """The support function h_P(d) = max over x in P of d.x, and a maximiser: ``(h, x)``."""
    return _native.polytope_support(p, d)
