"""The paper's values and two signal helpers, shared by the tests.

A module of its own rather than ``conftest.py``: the notebooks have a ``conftest.py``
too, and a test module importing ``conftest`` would get whichever pytest loaded last.
"""

from __future__ import annotations

import numpy as np

# Paper values (Sect. 4.1), written here once, independent of the toolbox.
CART_P = np.array([[20.0, 2.0], [2.0, 6.0]])
CART_K = np.array([2.0, 2.0])
CART_Q = 2.0 * np.eye(2)
A_CART = np.array([[0.0, 1.0], [-2.0, -2.0]])   # Lambda - B K^T with K = [2, 2]
B2 = np.array([[0.0], [1.0]])
# Genesio-Tesi (Sect. 4.2): K = [2, 2, 2]
A_GT = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2.0, -2.0, -2.0]])
GT_PRINTED_P = np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [10.0, 0.0, 5.0]])


def output(response, label):
    """One output signal of a response, by label."""
    return np.asarray(response.outputs)[list(response.output_labels).index(label)]


def window_max_abs(t, e, a, b):
    """max |e| over the samples with a <= t <= b (e may be 1-D or (k, N))."""
    e = np.atleast_2d(e)
    mask = (t >= a) & (t <= b)
    assert mask.any()
    return float(np.abs(e[:, mask]).max())
