"""The unit check's median (``terrainkit.validate._median``) is NumPy's, bit for bit, on what
it is given: obstacle sizes (differences of bounds: >= 0, never -0.0, perhaps infinite)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from terrainkit.validate import _median


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.floats(allow_nan=True, allow_infinity=True).map(abs)
        | st.sampled_from([0.0, 1.0, 2.0, float("inf")]),
        min_size=1,
        max_size=12,
    )
)
def test_the_median_is_numpys(values: list[float]) -> None:
    array = np.array(values, dtype=float)
    with np.errstate(all="ignore"):
        expected = float(np.median(array))
    got = _median(array)
    assert np.array_equal(np.array(got), np.array(expected), equal_nan=True)


def test_hand_cases() -> None:
    assert _median(np.array([3.0, 1.0, 2.0])) == 2.0
    assert _median(np.array([4.0, 1.0, 2.0, 3.0])) == 2.5
    assert _median(np.array([1e308, 1e308])) == float("inf")  # as NumPy's mean of the two
