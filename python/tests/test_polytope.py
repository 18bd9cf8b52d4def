"""The polytope helpers on sets whose answers are known in closed form."""

import numpy as np
import pytest

from tubesynth import polytope

SQUARE_H = (np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]), np.array([1.0, 1, 1, 1]))
SQUARE_V = np.array([[1.0, 1], [1, -1], [-1, 1], [-1, -1]])


def as_set(rows):
    return {tuple(np.round(r, 9)) for r in np.asarray(rows)}


def test_convert_both_ways():
    assert as_set(polytope.convert(SQUARE_H)) == as_set(SQUARE_V)
    a, b = polytope.convert(SQUARE_V)
    assert a.shape == (4, 2) and b.shape == (4,)
    # the same set: every vertex on the boundary, the centre strictly inside
    assert np.all(a @ SQUARE_V.T <= b[:, None] + 1e-9)
    assert np.all(b > 0)
    tri = np.array([[0.0, 0], [1, 0], [0, 1], [0.2, 0.2]])  # an interior point is dropped
    assert as_set(polytope.convert(polytope.convert(tri))) == as_set(tri[:3])


def test_minkowski_of_two_squares_is_the_doubled_square():
    s = polytope.minkowski(SQUARE_V, SQUARE_V)
    assert as_set(s) == as_set(2 * SQUARE_V)
    a, b = polytope.minkowski(SQUARE_H, SQUARE_V)
    assert as_set(polytope.convert((a, b))) == as_set(2 * SQUARE_V)


def test_pontryagin_of_squares():
    big = 3 * SQUARE_V
    assert as_set(polytope.pontryagin(big, SQUARE_V)) == as_set(2 * SQUARE_V)
    empty = polytope.pontryagin(SQUARE_V, big)
    assert empty.shape[0] == 0, "the square minus a larger one is empty"


def test_support_of_the_square():
    h, x = polytope.support(SQUARE_H, [1.0, 2.0])
    assert h == pytest.approx(3.0)
    np.testing.assert_allclose(x, [1.0, 1.0], atol=1e-9)
    h, _ = polytope.support(SQUARE_V, [-1.0, 0.5])
    assert h == pytest.approx(1.5)
