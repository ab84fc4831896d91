"""Bad input to the public functions is refused where it is given.

Every public entry point (``adaptive_hinf.__all__``, ``adaptive_hinf.design.__all__``,
the scenario factories of ``adaptive_hinf.paper``, ``simulate``, ``initial_state``,
``tracking_metrics``) must answer random bad input (NaN, inf, non-positive values
where positive ones are required, wrong shapes, wrong types, non-symmetric
matrices where symmetric ones are required) with a ``ValueError``, ``TypeError``
or :class:`adaptive_hinf.SimulationError`

* raised by the toolbox itself (the innermost frame of the traceback lies in
  ``adaptive_hinf``: not a ``LinAlgError`` or ``IndexError`` from deep inside
  numpy, scipy or python-control),
* whose message names the offending argument,

and never with a result (in particular not a silent NaN).

Cases that the files owned by other engineers do not handle yet are marked
``xfail(strict=True)`` with the file, function, input and a suggested check.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import traceback
import warnings
from functools import cache, lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

import adaptive_hinf as ah
from adaptive_hinf import design

PKG = os.path.dirname(os.path.abspath(ah.__file__))
ALLOWED = (ValueError, TypeError, ah.SimulationError)
NAN, INF = float("nan"), float("inf")

FAST = settings(max_examples=25, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
FEW = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])

# Paper values (Sect. 4.1), written here once.
K2 = np.array([2.0, 2.0])
P2 = np.array([[20.0, 2.0], [2.0, 6.0]])
Q2 = 2.0 * np.eye(2)
A2 = np.array([[0.0, 1.0], [-2.0, -2.0]])
B2 = np.array([[0.0], [1.0]])
K3 = np.array([2.0, 2.0, 2.0])
A3 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2.0, -2.0, -2.0]])


# --- the refusal criterion ----------------------------------------------------

def refused(fn, *names):
    """Call ``fn()``; it must raise one of ALLOWED from inside the toolbox with a
    message naming one of ``names`` (whole words).  Returns the exception."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            result = fn()
    except ALLOWED as exc:
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        where = os.path.abspath(frame.filename)
        assert where.startswith(PKG), (
            f"{type(exc).__name__} raised from {frame.filename}:{frame.lineno}, not by the "
            f"toolbox's own argument check: {exc}")
        msg = str(exc)
        assert any(re.search(rf"(?<!\w){re.escape(nm)}(?!\w)", msg) for nm in names), (
            f"the message does not name {names}: {msg!r}")
        return exc
    except Exception as exc:   # noqa: BLE001 - any other exception is the bug
        pytest.fail(f"{type(exc).__name__} instead of a clear refusal naming {names}: {exc}")
    if isinstance(result, (float, np.ndarray)) and not np.all(np.isfinite(result)):
        pytest.fail(f"silent non-finite result {result!r} instead of a refusal naming {names}")
    pytest.fail(f"accepted, returned {type(result).__name__}: {str(result)[:200]}")


@contextlib.contextmanager
def time_limit(seconds: float):
    """Fail (TimeoutError) instead of hanging: bad parameters can make a
    solver crawl."""
    def handler(signum, frame):
        raise TimeoutError(f"still running after {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_the_criterion_can_fail():
    """``refused`` fails on acceptance, on a NaN answer, on an error from inside
    numpy, and on a message that does not name the argument."""
    with pytest.raises(pytest.fail.Exception, match="accepted"):
        refused(lambda: 1.0, "x")
    with pytest.raises(pytest.fail.Exception, match="non-finite"):
        refused(lambda: float("nan"), "x")
    with pytest.raises(AssertionError, match="not by the toolbox"):
        refused(lambda: np.linalg.inv(np.zeros((2, 2, 3))), "x")
    with pytest.raises(AssertionError, match="does not name"):
        refused(lambda: ah.adaptation_law(-1.0), "delta1")
    with pytest.raises(pytest.fail.Exception, match="KeyError"):
        refused(lambda: {}["x"], "x")


# --- strategies -----------------------------------------------------------------

NONFINITE = st.sampled_from([NAN, INF, -INF])
NOT_A_NUMBER = st.sampled_from([None, "abc", "", 1j, 1.0 + 2.0j, [1.0, 2.0], (0.5,),
                                True, False, {}, np.array([0.5, 0.5])])
NUMERIC_STRING = st.sampled_from(["0.5", "1", "nan"])
BAD_REAL = st.one_of(NONFINITE, NOT_A_NUMBER, NUMERIC_STRING)
NONPOSITIVE = st.one_of(BAD_REAL, st.floats(max_value=0.0), st.integers(-10, 0))
NEGATIVE = st.one_of(BAD_REAL, st.floats(max_value=0.0, exclude_max=True),
                     st.integers(-10, -1))
BAD_NAME = st.sampled_from([None, 5, "", "a.b", ["plant"], 1.5])
BAD_ORDER = st.one_of(st.integers(max_value=0), st.sampled_from(
    [1.0, 2.5, "2", None, True, NAN, INF, [2]]))
NOT_ARRAYS = st.sampled_from([None, "abc", [[1.0, 2.0], [3.0]], [1j, 2.0], object(),
                              {"a": 1}, [[None, 1.0], [1.0, 1.0]]])


@st.composite
def bad_array(draw, shape, ok_shape=None, kinds=("nonfinite", "shape", "type")):
    """Not an array of ``shape`` with finite real entries: a NaN/inf entry, a
    shape ``ok_shape`` rejects, or not an array of reals at all."""
    ok_shape = ok_shape or (lambda s: s == shape)
    kind = draw(st.sampled_from(kinds))
    if kind == "nonfinite":
        M = draw(arrays(np.float64, shape, elements=st.floats(-10, 10)))
        idx = tuple(draw(st.integers(0, k - 1)) for k in shape)
        M[idx] = draw(NONFINITE)
        return M
    if kind == "shape":
        s = draw(array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)
                 .filter(lambda s: not ok_shape(s)))
        return draw(arrays(np.float64, s, elements=st.floats(-10, 10)))
    return draw(NOT_ARRAYS)


def square_ok(s):
    """Shapes a square matrix of any size may be given in (a scalar is 1 x 1)."""
    return (len(s) <= 1 and int(np.prod(s)) == 1) or (len(s) == 2 and s[0] == s[1] >= 1)


def gain_shape_ok(s):
    """Shapes any gain vector may have: (n,), (n, 1), (1, n), n >= 1."""
    return (len(s) == 1 and s[0] >= 1) or (len(s) == 2 and 1 in s and min(s) >= 1)


@st.composite
def nonsymmetric_pd(draw, n):
    """A matrix whose symmetric part is positive definite but which is not
    symmetric (by far more than rounding)."""
    G = draw(arrays(np.float64, (n, n), elements=st.floats(-3, 3)))
    S = G @ G.T + np.eye(n)
    i, j = draw(st.sampled_from([(i, j) for i in range(n) for j in range(n) if i < j]))
    e = draw(st.floats(0.1, 5.0)) * draw(st.sampled_from([-1.0, 1.0]))
    S[i, j] += e
    S[j, i] -= e
    return S


# --- adaptive_hinf.design -----------------------------------------------------------

@FAST
@given(n=BAD_ORDER)
def test_companion_refuses_bad_order(n):
    refused(lambda: design.companion(n), "n")


@pytest.mark.parametrize("call", [
    lambda n: design.companion(n), lambda n: design.hurwitz_gain(n, -np.arange(1.0, 3.0)),
    lambda n: ah.control_affine_plant(_f, _g, n), lambda n: ah.sinusoid_reference(1, 1, n),
    lambda n: ah.drive_reference(_f, n)])
def test_absurd_orders_are_refused_before_allocating(call):
    """n = 10^9 would ask for n x n matrices (or n signals): refused at once."""
    refused(lambda: call(10 ** 9), "n")


@FAST
@given(K=bad_array((2,), ok_shape=gain_shape_ok))
def test_closed_loop_matrix_refuses_bad_gain(K):
    refused(lambda: design.closed_loop_matrix(K), "K")


@FAST
@given(poles=st.one_of(
    bad_array((2,), ok_shape=lambda s: s in ((2,), (2, 1), (1, 2))),
    st.lists(st.floats(0.0, 10.0), min_size=2, max_size=2),     # not Hurwitz
    st.sampled_from(["ab", None, [-1.0, "x"], [-1.0, None]])))
def test_hurwitz_gain_refuses_bad_poles(poles):
    refused(lambda: design.hurwitz_gain(2, poles), "poles")


@FAST
@given(n=BAD_ORDER)
def test_hurwitz_gain_refuses_bad_order(n):
    refused(lambda: design.hurwitz_gain(n, [-1.0, -2.0]), "n")


@FAST
@given(which=st.sampled_from(["A", "W"]), data=st.data())
def test_solve_lyapunov_refuses_bad_matrices(which, data):
    if which == "A":
        A = data.draw(bad_array((2, 2), ok_shape=square_ok))
        refused(lambda: design.solve_lyapunov(A, np.eye(2)), "A")
    else:
        W = data.draw(st.one_of(bad_array((2, 2)), nonsymmetric_pd(2),
                                st.just(-np.eye(2)), st.just(np.diag([1.0, 0.0]))))
        refused(lambda: design.solve_lyapunov(A2, W), "W")


def test_solve_lyapunov_refuses_non_hurwitz_A():
    refused(lambda: design.solve_lyapunov(np.eye(2), np.eye(2)), "A")


def _is_finite_square(v, n) -> bool:
    """Whether v is an n x n array of finite reals (False for ragged or non-numeric v)."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.shape == (n, n) and bool(np.all(np.isfinite(a)))


def _riccati_args(which, value):
    args = {"A": A2, "B": B2, "Q": Q2, "rho": 0.3, "r": 0.09}
    args[which] = value
    return args


@st.composite
def bad_riccati_argument(draw):
    which = draw(st.sampled_from(["A", "B", "Q", "rho", "r"]))
    if which == "A":
        v = draw(bad_array((2, 2), ok_shape=square_ok))
    elif which == "B":
        v = draw(bad_array((2, 1), ok_shape=lambda s: s == (2,) or (len(s) == 2 and s[0] == 2
                                                                    and s[1] >= 1)))
    elif which == "Q":
        v = draw(st.one_of(bad_array((2, 2)), nonsymmetric_pd(2)))
    else:
        v = draw(NONPOSITIVE)
    return which, v


@FAST
@given(arg=bad_riccati_argument())
def test_solve_riccati_inequality_refuses_bad_input(arg):
    which, v = arg
    refused(lambda: design.solve_riccati_inequality(**_riccati_args(which, v)), which)


@FAST
@given(arg=bad_riccati_argument())
def test_check_riccati_inequality_refuses_bad_input(arg):
    which, v = arg
    if which == "Q" and _is_finite_square(v, 2):
        v = np.full((3, 3), 1.0)      # a non-symmetric Q is judged, not refused
    refused(lambda: design.check_riccati_inequality(P2, **_riccati_args(which, v)), which)


@pytest.mark.parametrize("fn", [design.check_riccati_inequality, design.solve_riccati_inequality])
@pytest.mark.parametrize("rho,r,name", [(1e-160, 1.0, "rho"), (0.3, 1e-320, "r"),
                                        (5e-324, 1.0, "rho")])
def test_riccati_refuses_rho_r_whose_coefficient_overflows(fn, rho, r, name):
    """1/rho^2 - 1/r must be a finite number: rho = 1e-160 made it inf, and the
    check answered with a NaN eigenvalue."""
    args = (P2, A2, B2, Q2) if fn is design.check_riccati_inequality else (A2, B2, Q2)
    refused(lambda: fn(*args, rho, r), name)


@FAST
@given(scale=st.floats(1e160, 1e300))
def test_check_riccati_inequality_refuses_overflowing_matrices(scale):
    """Entries of P so large that P B B^T P overflows: refused, not a NaN or
    inf eigenvalue (nor an overflow warning)."""
    exc = refused(lambda: design.check_riccati_inequality(
        P2 * scale, A2, B2, Q2, 0.3, 0.09), "P")
    assert "overflow" in str(exc)


@FAST
@given(P=bad_array((2, 2)))
def test_check_riccati_inequality_refuses_bad_P(P):
    refused(lambda: design.check_riccati_inequality(P, A2, B2, Q2, 0.3, 0.09), "P")


@FAST
@given(tol=st.one_of(NEGATIVE, st.just(None), st.just(INF)))
def test_check_riccati_inequality_refuses_bad_tol(tol):
    refused(lambda: design.check_riccati_inequality(P2, A2, B2, Q2, 0.3, 0.09, tol=tol),
            "tol")


@FAST
@given(P=nonsymmetric_pd(2))
def test_check_riccati_inequality_judges_a_nonsymmetric_P(P):
    """Where symmetry is what is being checked, a non-symmetric P does not hold
    (and the reason says why); it is not refused."""
    check = design.check_riccati_inequality(P, A2, B2, Q2, 0.3, 0.09)
    assert not check.holds and not check.symmetric and "symmetric" in check.reason


@FAST
@given(which=st.sampled_from(["P", "A"]), data=st.data())
def test_check_lyapunov_inequality_refuses_bad_input(which, data):
    if which == "P":
        P = data.draw(bad_array((3, 3)))
        refused(lambda: design.check_lyapunov_inequality(P, A3), "P")
    else:
        A = data.draw(bad_array((3, 3), ok_shape=square_ok))
        refused(lambda: design.check_lyapunov_inequality(np.eye(3), A), "A")


@FAST
@given(M=st.one_of(bad_array((2, 2), ok_shape=square_ok),
                   nonsymmetric_pd(2), nonsymmetric_pd(3), st.just(-np.eye(2))))
def test_check_symmetric_positive_definite_refuses(M):
    refused(lambda: design.check_symmetric_positive_definite(M, "M"), "M")


@FAST
@given(which=st.sampled_from(["A", "B", "Q"]), data=st.data())
def test_hinf_norm_refuses_bad_input(which, data):
    args = {"A": A2, "B": B2, "Q": Q2}
    if which == "A":
        args["A"] = data.draw(st.one_of(
            bad_array((2, 2), ok_shape=square_ok), st.just(np.eye(2))))
    elif which == "B":
        args["B"] = data.draw(bad_array((2, 1), ok_shape=lambda s: s == (2,) or (
            len(s) == 2 and s[0] == 2 and s[1] >= 1)))
    else:   # Q must be symmetric positive semidefinite
        args["Q"] = data.draw(st.one_of(bad_array((2, 2)), nonsymmetric_pd(2),
                                        st.just(-Q2), st.just(np.diag([1.0, -1.0]))))
    refused(lambda: design.hinf_norm(**args), which)


@FAST
@given(arg=bad_riccati_argument())
def test_smallest_attenuation_refuses_bad_input(arg):
    which, v = arg
    if which == "rho":
        which, v = "r", v
    args = _riccati_args(which, v)
    del args["rho"]
    refused(lambda: design.smallest_attenuation(method="hamiltonian", **args), which)


@FAST
@given(method=st.sampled_from(["LMI", "", None, 3, "riccati"]))
def test_smallest_attenuation_refuses_bad_method(method):
    refused(lambda: design.smallest_attenuation(A2, B2, Q2, 0.09, method=method), "method")


@FAST
@given(arg=bad_riccati_argument())
def test_lmi_synthesis_refuses_bad_input(arg):
    pytest.importorskip("cvxpy")
    which, v = arg
    refused(lambda: design.lmi_synthesis(**_riccati_args(which, v)), which)


@FAST
@given(which=st.sampled_from(["objective", "margin", "p_max"]), data=st.data())
def test_lmi_synthesis_refuses_bad_options(which, data):
    pytest.importorskip("cvxpy")
    kwargs = {"objective": "max_margin"}
    if which == "objective":
        kwargs["objective"] = data.draw(st.sampled_from(["min", None, 1, "MIN_TRACE"]))
    elif which == "margin":
        margin = data.draw(NEGATIVE)
        kwargs = {"margin": -1.0 if margin is None else margin}   # None: the default
    else:
        p_max = data.draw(NONPOSITIVE)
        kwargs["p_max"] = -1.0 if p_max is None else p_max   # None: the default
    refused(lambda: design.lmi_synthesis(A2, B2, Q2, 0.3, 0.05, **kwargs), which)


# --- plants ---------------------------------------------------------------------------

def _f(X, t):
    return -X[0]


def _g(X, t):
    return 1.0


@FAST
@given(which=st.sampled_from(["f", "g", "n", "states", "name"]), data=st.data())
def test_control_affine_plant_refuses_bad_input(which, data):
    args = {"f": _f, "g": _g, "n": 2}
    if which in ("f", "g"):
        args[which] = data.draw(st.sampled_from([None, 1.0, "f", [_f]]))
    elif which == "n":
        args["n"] = data.draw(BAD_ORDER)
    elif which == "states":
        args["states"] = data.draw(st.sampled_from(
            ["ab", ["a"], ["a", "b", "c"], [1, 2], ["a", "a"], ["a", "b.c"], None]
        ).filter(lambda v: v is not None))
    else:
        args["name"] = data.draw(BAD_NAME)
    refused(lambda: ah.control_affine_plant(**args), which)


@FAST
@given(which=st.sampled_from(["n", "name", "states", "f"]), data=st.data())
def test_ControlAffinePlant_refuses_bad_input(which, data):
    args = {"n": 2, "name": "plant", "states": ["x[0]", "x[1]"]}
    f = _f
    if which == "n":
        args["n"] = data.draw(BAD_ORDER)
    elif which == "name":
        args["name"] = data.draw(BAD_NAME)
    elif which == "states":
        args["states"] = data.draw(st.sampled_from(["ab", ["a"], [1, 2], None]))
    else:
        f = data.draw(st.sampled_from([None, 1.0]))
    refused(lambda: ah.ControlAffinePlant(f, _g, **args), which)


@FAST
@given(which=st.sampled_from(["length", "gravity", "cart_mass", "pole_mass", "name"]),
       data=st.data())
def test_cart_pendulum_refuses_bad_input(which, data):
    if which in ("length", "gravity", "cart_mass"):
        v = data.draw(NONPOSITIVE)
    elif which == "pole_mass":
        v = data.draw(NEGATIVE)
    else:
        v = data.draw(BAD_NAME)
    refused(lambda: ah.cart_pendulum(**{which: v}), which)


@FAST
@given(which=st.sampled_from(["a", "b", "c"]), v=BAD_REAL)
def test_genesio_tesi_refuses_bad_coefficients(which, v):
    args = {"a": 6.0, "b": 2.92, "c": 1.2}
    args[which] = v
    refused(lambda: ah.genesio_tesi(**args), which)


@FAST
@given(name=BAD_NAME)
def test_genesio_tesi_refuses_bad_name(name):
    refused(lambda: ah.genesio_tesi(name=name), "name")


@FAST
@given(fn=st.sampled_from([ah.paper_cart_mass, ah.paper_pole_mass,
                           ah.paper_genesio_tesi_theta]),
       t=st.one_of(NONFINITE, st.sampled_from(["abc", None, [0.0, NAN], np.array([1.0, INF]),
                                               True])))
def test_paper_profiles_refuse_bad_time(fn, t):
    """The paper's mass and parameter profiles: no NaN out for a NaN t."""
    refused(lambda: fn(t), "t")


@FAST
@given(t=st.one_of(st.floats(max_value=0.0, exclude_max=True, allow_infinity=False),
                   st.just(-0.3611)))
def test_paper_pole_mass_refuses_negative_time(t):
    """The denominator of m_p(t) vanishes near t = -0.361: the profile is for t >= 0."""
    refused(lambda: ah.paper_pole_mass(t), "t")


# --- bounds -----------------------------------------------------------------------------

@FAST
@given(which=st.sampled_from(["L", "phi", "b", "n_params", "evaluate", "description"]),
       data=st.data())
def test_UncertaintyBounds_refuses_bad_input(which, data):
    args = {"L": _g, "phi": _g, "b": _g, "n_params": 1}
    if which == "n_params":
        args["n_params"] = data.draw(BAD_ORDER)
    elif which == "description":
        args["description"] = data.draw(st.sampled_from([None, 3, ["a"]]))
    else:
        args[which] = data.draw(st.sampled_from([1.0, "L", [_g]]))
    refused(lambda: ah.UncertaintyBounds(**args), which)


@FAST
@given(which=st.sampled_from(["length", "gravity", "m_max"]), v=NONPOSITIVE)
def test_cart_pendulum_bounds_refuses_bad_input(which, v):
    refused(lambda: ah.cart_pendulum_bounds(**{which: v}), which)


@FEW
@given(which=st.sampled_from(["box", "T", "alpha", "n_states", "states", "theta", "seed"]),
       data=st.data())
def test_audit_refuses_bad_input(which, data):
    args = {"box": [(-1.0, 1.0), (-2.0, 2.0)], "alpha": 0.5, "n_states": 5, "n_times": 3}
    if which == "box":
        args["box"] = data.draw(st.one_of(bad_array((2, 2)), st.just([(1.0, -1.0), (0, 1)])))
    elif which == "T":
        args["T"] = data.draw(NONPOSITIVE)
    elif which == "alpha":
        args["alpha"] = data.draw(NEGATIVE)
    elif which == "n_states":
        args["n_states"] = data.draw(BAD_ORDER)
    elif which == "states":
        v = data.draw(bad_array((4, 2), ok_shape=lambda s: (
            len(s) == 2 and s[1] == 2) or s == (2,)))
        args["states"] = "none" if v is None else v   # None: no extra states, the default
    elif which == "theta":
        args["theta"] = data.draw(st.sampled_from([1.0, "theta"]))
    else:
        args["seed"] = data.draw(st.sampled_from([-1, 1.5, "s", None]))
    refused(lambda: ah.bounds.audit(ah.cart_pendulum(), ah.cart_pendulum_bounds(), **args),
            which)


# --- references and disturbances -----------------------------------------------------------

@FAST
@given(which=st.sampled_from(["amplitude", "frequency", "phase", "n", "name"]), data=st.data())
def test_sinusoid_reference_refuses_bad_input(which, data):
    args = {"amplitude": 0.12, "frequency": 1.0, "n": 2}
    args[which] = data.draw({"amplitude": BAD_REAL, "frequency": NONPOSITIVE,
                             "phase": BAD_REAL, "n": BAD_ORDER, "name": BAD_NAME}[which])
    refused(lambda: ah.sinusoid_reference(**args), which)


@FAST
@given(which=st.sampled_from(["fun", "n", "name"]), data=st.data())
def test_function_reference_refuses_bad_input(which, data):
    args = {"fun": lambda t: [0.0, 0.0, 0.0], "n": 2}
    if which == "fun":
        out = data.draw(st.sampled_from([[NAN, 0.0, 0.0], [0.0, INF, 0.0], ["a", 0.0, 0.0],
                                         [0.0, 0.0], None, [[0.0], [0.0], [0.0]]]))
        args["fun"] = data.draw(st.sampled_from([None, 1.0, lambda t: out]))
    elif which == "n":
        args["n"] = data.draw(BAD_ORDER)
    else:
        args["name"] = data.draw(BAD_NAME)
    refused(lambda: ah.function_reference(**args), which)


@FAST
@given(which=st.sampled_from(["f", "n", "name"]), data=st.data())
def test_drive_reference_refuses_bad_input(which, data):
    args = {"f": _f, "n": 2}
    args[which] = data.draw({"f": st.sampled_from([None, 1.0, "f"]), "n": BAD_ORDER,
                             "name": BAD_NAME}[which])
    refused(lambda: ah.drive_reference(**args), which)


@FAST
@given(which=st.sampled_from(["a", "b", "c", "name"]), data=st.data())
def test_genesio_tesi_drive_refuses_bad_input(which, data):
    v = data.draw(BAD_NAME if which == "name" else BAD_REAL)
    refused(lambda: ah.genesio_tesi_drive(**{which: v}), which)


@FAST
@given(which=st.sampled_from(["amplitude", "frequency", "decay", "name"]), data=st.data())
def test_sinusoid_disturbance_refuses_bad_input(which, data):
    args = {"amplitude": 2.0, "frequency": 5.0}
    args[which] = data.draw({"amplitude": BAD_REAL, "frequency": NONPOSITIVE,
                             "decay": NEGATIVE, "name": BAD_NAME}[which])
    refused(lambda: ah.sinusoid_disturbance(**args), which)


@FAST
@given(which=st.sampled_from(["fun", "name"]), data=st.data())
def test_function_disturbance_refuses_bad_input(which, data):
    if which == "fun":
        out = data.draw(st.sampled_from([NAN, INF, "a", None, [1.0, 2.0], 1j]))
        fun = data.draw(st.sampled_from([None, 1.0, lambda t: out]))
        refused(lambda: ah.function_disturbance(fun), "fun")
    else:
        name = data.draw(BAD_NAME)
        refused(lambda: ah.function_disturbance(lambda t: 0.0, name=name), "name")


@FAST
@given(name=BAD_NAME)
def test_zero_disturbance_refuses_bad_name(name):
    refused(lambda: ah.zero_disturbance(name=name), "name")


# --- controllers and adaptation law ------------------------------------------------------

@cache
def _bounds():
    return ah.cart_pendulum_bounds()


@st.composite
def bad_controller_argument(draw, theorem):
    names = ["bounds", "K", "P", "delta1", "delta2", "sigma1", "sigma2", "smoothing_floor"]
    if theorem == 1:
        names.append("r")
    which = draw(st.sampled_from(names))
    if which == "bounds":
        v = draw(st.sampled_from([None, "bounds", 1.0, lambda X: 0.0]))
    elif which == "K":
        v = draw(st.one_of(bad_array((2,), ok_shape=gain_shape_ok),
                           st.just(np.array([-1.0, 2.0])),       # A not Hurwitz
                           st.just(np.array([0.0, 0.0]))))
    elif which == "P":
        v = draw(st.one_of(bad_array((2, 2)), nonsymmetric_pd(2), st.just(-P2),
                           st.just(np.diag([1.0, 0.0]))))
    elif which.startswith("delta") or which == "r":
        v = draw(NONPOSITIVE)
    elif which.startswith("sigma"):
        v = draw(NEGATIVE)
    else:
        v = draw(st.one_of(NEGATIVE, st.floats(1.0, 100.0, exclude_min=True)))
    return which, v


@FAST
@given(arg=bad_controller_argument(1))
def test_hinf_controller_refuses_bad_input(arg):
    which, v = arg
    args = {"bounds": _bounds(), "K": K2, "P": P2, "r": 0.09}
    args[which] = v
    names = (which, "A") if which == "K" else (which,)
    refused(lambda: ah.hinf_controller(**args), *names)


@FAST
@given(arg=bad_controller_argument(2))
def test_adaptive_controller_refuses_bad_input(arg):
    which, v = arg
    args = {"bounds": _bounds(), "K": K2, "P": P2}
    args[which] = v
    names = (which, "A") if which == "K" else (which,)
    refused(lambda: ah.adaptive_controller(**args), *names)


@FAST
@given(arg=bad_controller_argument(2).filter(lambda a: a[0] not in ("bounds", "K", "P")),
       strict=st.sampled_from([None, "yes", 1, 0.0]))
def test_smoothing_refuses_bad_input(arg, strict):
    which, v = arg
    refused(lambda: ah.Smoothing(**{which: v}), which)
    refused(lambda: ah.Smoothing(strict=strict), "strict")


@FAST
@given(which=st.sampled_from(["rho", "r", "gamma", "Q", "poles"]), data=st.data())
def test_hinf_design_refuses_bad_input(which, data):
    if which == "Q":
        # (a list of positive numbers is a valid Q: diagonal weights)
        v = data.draw(st.one_of(NONFINITE, NUMERIC_STRING, st.floats(max_value=0.0),
                                st.integers(-10, 0), st.sampled_from([None, "abc", 1j, {}]),
                                st.just([1.0, -1.0]), st.just([[1.0, 2.0], [0.0, 1.0]]),
                                st.just(-np.eye(2)), NOT_ARRAYS))
    elif which == "poles":
        v = data.draw(st.one_of(st.just((-1.0, 0.0)), st.just((1.0,)), st.just(()),
                                st.just([-1.0, NAN]), NOT_ARRAYS))
    else:
        v = data.draw(NONPOSITIVE)
    refused(lambda: ah.design.HinfDesign(**{which: v}), which)
    if which == "poles":
        refused(lambda: ah.design.check_poles(v), "poles")
        refused(lambda: ah.design.check_poles([-1.0, -2.0], n=3), "poles")


@FEW
@given(fn=st.sampled_from([ah.hinf_controller, ah.adaptive_controller]),
       which=st.sampled_from(["delta1", "sigma2", "smoothing_floor", "strict"]),
       smoothing=st.sampled_from([None, 0.5, {"delta1": 0.5}]))
def test_controllers_refuse_smoothing_twice_or_not_a_record(fn, which, smoothing):
    kwargs = {"r": 0.09} if fn is ah.hinf_controller else {}
    value = {"delta1": 0.3, "sigma2": 0.3, "smoothing_floor": 0.01, "strict": True}[which]
    refused(lambda: fn(_bounds(), K2, P2, smoothing=ah.Smoothing(), **{which: value},
                       **kwargs), which)
    if smoothing is not None:
        refused(lambda: fn(_bounds(), K2, P2, smoothing=smoothing, **kwargs), "smoothing")


@FAST
@given(P=nonsymmetric_pd(2), fn=st.sampled_from([ah.hinf_controller, ah.adaptive_controller]))
def test_controllers_refuse_a_nonsymmetric_P(P, fn):
    kwargs = {"r": 0.09} if fn is ah.hinf_controller else {}
    exc = refused(lambda: fn(_bounds(), K2, P, **kwargs), "P")
    assert "symmetric" in str(exc)


@FEW
@given(name=st.sampled_from([5, None, 1.5]),
       fn=st.sampled_from([ah.hinf_controller, ah.adaptive_controller]))
def test_controllers_refuse_bad_name(name, fn):
    kwargs = {"r": 0.09} if fn is ah.hinf_controller else {}
    refused(lambda: fn(_bounds(), K2, P2, name=name, **kwargs), "name")


def test_TrackingController_refuses_bad_theorem():
    refused(lambda: ah.TrackingController(3, _bounds(), K2, P2, 0.09, (0.5, 0.1, 0.5, 0.1),
                                          1e-3, name="controller"), "theorem")


@FAST
@given(which=st.sampled_from(["gamma", "leakage", "alpha_max"]), data=st.data())
def test_adaptation_law_refuses_bad_input(which, data):
    v = data.draw(NEGATIVE if which == "leakage" else NONPOSITIVE)
    if which == "alpha_max" and v is None:   # None: no projection, the default
        v = -1.0
    args = {"gamma": 0.5, which: v}
    refused(lambda: ah.adaptation_law(**args), which)


@FEW
@given(name=st.sampled_from([5, None, 1.5]))
def test_adaptation_law_refuses_bad_name(name):
    refused(lambda: ah.adaptation_law(0.5, name=name), "name")


# --- closed loop, initial state ------------------------------------------------------------

@cache
def _scenario():
    return ah.paper.cart_pendulum_scenario(case=1, rho=1.0)


@FAST
@given(which=st.sampled_from(["plant", "reference", "controller", "adaptation",
                              "disturbance"]),
       v=st.sampled_from([1.0, "plant", np.eye(2), None]))
def test_closed_loop_refuses_non_blocks(which, v):
    if which == "disturbance" and v is None:   # None: d = 0, the default
        v = 1.0
    blocks = dict(_scenario().blocks)
    blocks[which] = v
    refused(lambda: ah.closed_loop(**blocks), which)


def test_closed_loop_refuses_mismatched_blocks():
    blocks = dict(_scenario().blocks, plant=ah.genesio_tesi())
    refused(lambda: ah.closed_loop(**blocks), "plant")
    blocks = dict(_scenario().blocks, reference=ah.sinusoid_reference(1.0, 1.0, 3))
    refused(lambda: ah.closed_loop(**blocks), "reference")


@FAST
@given(v=st.one_of(st.sampled_from([[NAN, 0.0], [0.0, INF], [1.0, 2.0, 3.0], [[1.0, 2.0]]]),
                   st.lists(st.floats(-1, 1), min_size=3, max_size=5)))
def test_initial_state_refuses_bad_values(v):
    refused(lambda: ah.initial_state(_scenario().system, {"plant": v}), "plant")


def test_initial_state_refuses_unknown_block():
    refused(lambda: ah.initial_state(_scenario().system, {"plnt": [0.0, 0.0]}), "plnt")


@FEW
@given(values=st.sampled_from([None, 1.0, {"plant": "abc"}, {"plant": None},
                               {"plant": [1j, 0.0]}]))
def test_initial_state_refuses_bad_values_type(values):
    refused(lambda: ah.initial_state(_scenario().system, values), "values", "plant")


@FEW
@given(system=st.sampled_from([None, 1.0, "closed_loop"]))
def test_initial_state_refuses_bad_system(system):
    refused(lambda: ah.initial_state(system, {}), "system")


# --- simulate ---------------------------------------------------------------------------------

SHORT = np.linspace(0.0, 0.01, 3)


@FEW
@given(timepts=st.one_of(NONFINITE, st.floats(max_value=0.0),
                         st.sampled_from([[0.0, 1.0, 0.5], [0.0, 0.0], [0.0], [0.0, NAN],
                                          [[0.0, 1.0], [2.0, 3.0]], [1.0, INF]])))
def test_simulate_refuses_bad_timepts(timepts):
    s = _scenario()
    refused(lambda: ah.simulate(s.system, timepts, s.initial_state), "timepts", "T")


@FEW
@given(x0=st.sampled_from([[NAN, 0.0, 0.0], [0.0, INF, 0.0], [0.0, 0.0], [0.0] * 4]))
def test_simulate_refuses_bad_initial_state(x0):
    s = _scenario()
    refused(lambda: ah.simulate(s.system, SHORT, x0), "initial_state")


def test_simulate_refuses_an_open_loop():
    refused(lambda: ah.simulate(ah.cart_pendulum(), SHORT, [0.0, 0.0]), "inputs")


@FEW
@given(which=st.sampled_from(["timepts", "initial_state"]),
       v=st.sampled_from(["abc", None, [0.0, "x"]]))
def test_simulate_refuses_non_numeric_arrays(which, v):
    s = _scenario()
    args = {"timepts": SHORT, "initial_state": s.initial_state, which: v}
    refused(lambda: ah.simulate(s.system, **args), which)


@FEW
@given(system=st.sampled_from([None, 1.0, "closed_loop"]))
def test_simulate_refuses_bad_system(system):
    refused(lambda: ah.simulate(system, SHORT, [0.0, 0.0, 0.0]), "system")


@FEW
@given(which=st.sampled_from(["rtol", "atol"]),
       v=st.sampled_from([NAN, INF, -1.0, 0.0, "1e-6", None]))
def test_simulate_refuses_bad_tolerances(which, v):
    s = _scenario()
    with time_limit(10.0):
        refused(lambda: ah.simulate(s.system, SHORT, s.initial_state, **{which: v}), which)


# The parameters a user may override at simulation time, with the values the
# block factories refuse.
PARAM_CASES = [
    ("adaptation.gamma", -0.5), ("adaptation.gamma", 0.0), ("adaptation.gamma", NAN),
    ("adaptation.gamma", "0.5"),
    ("controller.delta1", -0.5), ("controller.delta2", 0.0), ("controller.delta1", INF),
    ("controller.sigma1", -5.0), ("controller.sigma2", NAN),
    ("controller.r", 0.0), ("controller.r", -1.0), ("controller.r", NAN),
    ("controller.smoothing_floor", -1.0),
    ("reference.frequency", INF), ("reference.amplitude", NAN),
    ("disturbance.decay", -1.0), ("disturbance.amplitude", NAN),
]


@pytest.mark.parametrize("key,value", PARAM_CASES)
def test_simulate_refuses_bad_params(key, value):
    s = _scenario()
    with time_limit(3.0):
        refused(lambda: ah.simulate(s.system, SHORT, s.initial_state, params={key: value}),
                key)


@pytest.mark.parametrize("params", [{"adaptation.gama": 1.0}, {"gamma": 1.0}, [1.0]])
def test_simulate_refuses_unknown_params(params):
    s = _scenario()
    refused(lambda: ah.simulate(s.system, SHORT, s.initial_state, params=params),
            "params", "adaptation.gama", "gamma")


# --- tracking metrics -----------------------------------------------------------------------

@cache
def _response():
    s = _scenario()
    return ah.simulate(s.system, np.linspace(0.0, 0.5, 11), s.initial_state)


@FEW
@given(components=st.sampled_from([[5], [-1]]))
def test_tracking_metrics_refuses_out_of_range_components(components):
    refused(lambda: ah.tracking_metrics(_response(), components), "yr[5]", "yr[-1]",
            "components")


@pytest.mark.parametrize("fn", [ah.tracking_metrics, ah.tracking_error])
def test_tracking_error_refuses_component_n(fn):
    refused(lambda: fn(_response(), [2]), "components")


@FEW
@given(components=st.sampled_from(["a", 0, [0.5], [None], [True]]))
def test_tracking_metrics_refuses_bad_components(components):
    refused(lambda: ah.tracking_metrics(_response(), components), "components")


@FEW
@given(response=st.sampled_from([None, 1.0, np.zeros((3, 3))]))
def test_tracking_metrics_refuses_bad_response(response):
    refused(lambda: ah.tracking_metrics(response), "response")


# --- paper scenarios --------------------------------------------------------------------------

@FEW
@given(case=st.sampled_from([0, 3, -1, "1", None, True, 1.5, NAN]))
def test_cart_pendulum_scenario_refuses_bad_case(case):
    refused(lambda: ah.paper.cart_pendulum_scenario(case=case), "case")


@FEW
@given(rho=st.one_of(NONFINITE, st.floats(max_value=0.0), st.sampled_from(
    [None, "abc", 1j, [0.3]])))
def test_cart_pendulum_scenario_refuses_bad_rho(rho):
    refused(lambda: ah.paper.cart_pendulum_scenario(rho=rho), "rho")


@pytest.mark.parametrize("rho", [1e-200, 1e200, "0.3", True])
def test_cart_pendulum_scenario_names_rho(rho):
    refused(lambda: ah.paper.cart_pendulum_scenario(rho=rho), "rho")


@FEW
@given(P=st.one_of(bad_array((3, 3), kinds=("nonfinite", "shape")),
                   st.sampled_from(["printed", "", "LYAPUNOV"]),
                   nonsymmetric_pd(3), st.just(-np.eye(3))))
def test_genesio_tesi_scenario_refuses_bad_P(P):
    refused(lambda: ah.paper.genesio_tesi_scenario(P=P), "P")


def test_genesio_tesi_scenario_refuses_non_numeric_P():
    refused(lambda: ah.paper.genesio_tesi_scenario(P=[["a"] * 3] * 3), "P")


@FEW
@given(name=st.sampled_from(["cart", "", "GENESIO_TESI", 3, None]))
def test_scenario_refuses_unknown_name(name):
    refused(lambda: ah.paper.scenario(name), "scenario")


def test_scenario_refuses_unhashable_name():
    refused(lambda: ah.paper.scenario(["genesio_tesi"]), "scenario")


# --- actuators, sensors and sampled-data loops -----------------------------------------------

@FAST
@given(which=st.sampled_from(["limit", "lower"]), data=st.data())
def test_saturation_refuses_bad_limits(which, data):
    if which == "limit":
        refused(lambda: ah.saturation(data.draw(NONPOSITIVE)), "limit")
    else:
        lower = data.draw(st.one_of(NONFINITE, st.floats(1.0, 1e6)))
        refused(lambda: ah.saturation(1.0, lower=lower), "lower")


@pytest.mark.parametrize("kwargs", [{"lower": "x"}, {"lower": [0.0]}, {"name": 5}])
def test_saturation_refuses_non_numeric_lower_and_bad_name(kwargs):
    refused(lambda: ah.saturation(1.0, **kwargs), *kwargs)


@FAST
@given(which=st.sampled_from(["amplitude", "n", "band"]), data=st.data())
def test_sinusoidal_noise_refuses_bad_input(which, data):
    args = {"amplitude": 0.1, "n": 2}
    if which == "amplitude":
        args["amplitude"] = data.draw(st.sampled_from([NAN, INF, -0.1, [0.1, NAN]]))
    elif which == "n":
        args["n"] = data.draw(st.sampled_from([0, -1, 1.5, "2", None, True]))
    else:
        args["band"] = data.draw(st.sampled_from([(0.0, 1.0), (2.0, 1.0), (1.0, INF),
                                                  (NAN, 1.0), (-1.0, 1.0)]))
    refused(lambda: ah.sinusoidal_noise(**args), which)


@pytest.mark.parametrize("kwargs", [{"terms": 0}, {"terms": -1}, {"seed": -1}, {"seed": "a"},
                                    {"band": (1.0,)}, {"band": "ab"}, {"amplitude": "x"},
                                    {"amplitude": [0.1, 0.1, 0.1]}])
def test_sinusoidal_noise_refuses_bad_options(kwargs):
    args = dict({"amplitude": 0.1, "n": 2}, **kwargs)
    refused(lambda: ah.sinusoidal_noise(**args), *kwargs)


@FAST
@given(which=st.sampled_from(["n", "noise"]), data=st.data())
def test_noisy_sensor_refuses_bad_input(which, data):
    if which == "n":
        refused(lambda: ah.noisy_sensor(data.draw(BAD_ORDER), lambda t: np.zeros(2)), "n")
    else:
        noise = data.draw(st.sampled_from([None, 1.0, lambda t: np.zeros(3)]))
        refused(lambda: ah.noisy_sensor(2, noise), "noise")


def test_noisy_sensor_refuses_nan_noise():
    refused(lambda: ah.noisy_sensor(2, lambda t: np.array([NAN, 0.0])), "noise")


@FAST
@given(fn=st.sampled_from(["controller", "adaptation", "plant", "loop"]), dt=NONPOSITIVE)
def test_sampled_blocks_refuse_bad_dt(fn, dt):
    b = _scenario().blocks
    call = {"controller": lambda: ah.sampled_controller(b["controller"], dt),
            "adaptation": lambda: ah.sampled_adaptation_law(b["adaptation"], dt),
            "plant": lambda: ah.sampled_plant(b["plant"], b["reference"], b["disturbance"],
                                              dt),
            "loop": lambda: ah.sampled_closed_loop(**b, dt=dt)}[fn]
    refused(call, "dt")


@FEW
@given(substeps=st.sampled_from([0, -1, 1.5, "2", True]))
def test_sampled_plant_refuses_bad_substeps(substeps):
    b = _scenario().blocks
    refused(lambda: ah.sampled_plant(b["plant"], b["reference"], b["disturbance"], 0.01,
                                     substeps=substeps), "substeps")


@pytest.mark.parametrize("make, words", [
    (lambda: ah.sampled_observer(None, 1e-3), ("observer",)),
    (lambda: ah.sampled_observer(ah.saturation(1.0), 1e-3), ("observer", "no states")),
    (lambda: ah.sampled_observer(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], name="lin"),
                                 1e-3), ("observer", "template")),
    (lambda: ah.sampled_observer(ah.observers.high_gain_observer(2, limits=[1, 1]), 0.0),
     ("dt",)),
    (lambda: ah.sampled_observer(ah.observers.high_gain_observer(2, limits=[1, 1]), 1e-3,
                                 substeps=0), ("substeps",)),
])
def test_sampled_observer_refuses_bad_input(make, words):
    refused(make, *words)


def test_sampled_controller_refuses_a_non_controller():
    refused(lambda: ah.sampled_controller(None, 0.01), "controller")


@pytest.mark.parametrize("which", ["adaptation", "plant", "loop"])
def test_sampled_blocks_refuse_non_blocks(which):
    b = _scenario().blocks
    call = {"adaptation": lambda: ah.sampled_adaptation_law(None, 0.01),
            "plant": lambda: ah.sampled_plant(None, b["reference"], b["disturbance"], 0.01),
            "loop": lambda: ah.sampled_closed_loop(**dict(b, plant=None), dt=0.01)}[which]
    refused(call, "adaptation", "plant")


# --- every public callable is covered ----------------------------------------------------------

def test_every_public_callable_is_exercised():
    """A new public function must get a bad-input test here."""
    source = open(__file__).read()
    public = [n for n in ah.__all__ if callable(getattr(ah, n)) and not isinstance(
        getattr(ah, n), type(ah))]
    public += [n for n in design.__all__ if callable(getattr(design, n))]
    public += ["cart_pendulum_scenario", "genesio_tesi_scenario", "scenario"]
    exempt = {"citation", "SimulationError", "DesignHintWarning", "InequalityCheck",
              "genesio_tesi_bounds",
              "tracking_error"}   # no arguments / exception and result types
    missing = [n for n in public if n not in exempt
               and not re.search(rf"\b(ah|design|ah\.paper)\.{re.escape(n)}\b", source)]
    assert not missing, f"public callables without a bad-input test: {missing}"


# --- observers, rate limiter, closed_loop's actuator/sensor/observer -------------------

import control as ct  # noqa: E402


@pytest.mark.parametrize("kwargs, names", [
    (dict(n=2, epsilon=0.0, limits=1.0), ("epsilon",)),
    (dict(n=2, epsilon=-1e-3, limits=1.0), ("epsilon",)),
    (dict(n=0, limits=1.0), ("n",)),
    (dict(n=2.5, limits=1.0), ("n",)),
    (dict(n=2, limits=None), ("limits",)),
    (dict(n=2, limits=[1.0, 2.0, 3.0]), ("limits",)),
    (dict(n=2, limits=[1.0, -2.0]), ("limits",)),
    (dict(n=2, limits=1.0, alpha=[1.0, -1.0]), ("alpha",)),
    (dict(n=2, limits=1.0, alpha=[1.0]), ("alpha",)),
    (dict(n=2, limits=1.0, input_gain="x"), ("input_gain",)),
    (dict(n=2, limits=1.0, name="a.b"), ("name",)),
])
def test_high_gain_observer_refuses(kwargs, names):
    refused(lambda: ah.observers.high_gain_observer(**kwargs), *names)


@pytest.mark.parametrize("kwargs, names", [
    (dict(n=2, poles=[-1.0]), ("poles",)),
    (dict(n=2, poles=[-1.0, 1.0]), ("poles",)),
    (dict(n=2, poles=[-1.0, -1.0]), ("poles",)),
    (dict(n=2, poles="fast"), ("poles",)),
    (dict(n=-1, poles=[-1.0]), ("n",)),
    (dict(n=2, poles=[-1.0, -2.0], limits=0.0), ("limits",)),
])
def test_luenberger_observer_refuses(kwargs, names):
    refused(lambda: ah.observers.luenberger_observer(**kwargs), *names)


def test_observer_epsilon_override_is_checked():
    s = _scenario()
    sensor = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    loop = ah.closed_loop(**s.blocks, sensor=sensor,
                          observer=ah.observers.high_gain_observer(2, limits=1.0))
    refused(lambda: ah.simulate(loop, 1.0, np.zeros(loop.nstates),
                                params={"observer.epsilon": -1.0}), "observer.epsilon")


@pytest.mark.parametrize("kwargs, names", [
    (dict(rate=0.0), ("rate",)), (dict(rate=np.inf), ("rate",)),
    (dict(rate=1.0, time_constant=0.0), ("time_constant",)),
    (dict(rate=1.0, name=""), ("name",)),
])
def test_rate_limiter_refuses(kwargs, names):
    refused(lambda: ah.rate_limiter(**kwargs), *names)


def test_closed_loop_refuses_mismatched_actuator_sensor_observer():
    b = _scenario().blocks
    angle = ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor")
    two_in = ct.ss([], [], [], [[1, 1]], inputs=2, outputs=1, name="act")
    refused(lambda: ah.closed_loop(**b, actuator=two_in), "actuator")
    refused(lambda: ah.closed_loop(**b, actuator=[]), "actuator")
    refused(lambda: ah.closed_loop(**b, actuator=[ah.saturation(1.0), "lag"]), "actuator")
    refused(lambda: ah.closed_loop(**b, actuator=ct.tf([1], [1, 1], dt=0.1, name="d")),
            "actuator")
    refused(lambda: ah.closed_loop(**b, sensor=angle), "sensor", "observer")
    refused(lambda: ah.closed_loop(**b, sensor=ct.ss([], [], [], [[1, 0, 0]], inputs=3,
                                                     outputs=1, name="sensor"),
                                   observer=ah.observers.high_gain_observer(2, limits=1.0)),
            "sensor")
    refused(lambda: ah.closed_loop(**b, sensor=angle,
                                   observer=ah.observers.high_gain_observer(3, limits=1.0)),
            "observer")
    refused(lambda: ah.closed_loop(**b, observer=ah.observers.high_gain_observer(
        2, limits=1.0)), "observer")          # no sensor: the observer would read 2 + u

# --- the plant library and the gallery -----------------------------------------------------

@FAST
@given(which=st.sampled_from(["mass", "damping", "stiffness", "hardening", "name"]),
       data=st.data())
def test_mass_spring_damper_refuses_bad_input(which, data):
    if which == "name":
        v = data.draw(BAD_NAME)
    elif which == "mass":
        v = data.draw(NONPOSITIVE)
    else:
        v = data.draw(NEGATIVE)
    refused(lambda: ah.mass_spring_damper(**{which: v}), which)


@FAST
@given(which=st.sampled_from(["mu", "omega", "gain", "name"]), data=st.data())
def test_van_der_pol_refuses_bad_input(which, data):
    v = data.draw(BAD_NAME if which == "name" else NEGATIVE if which == "mu" else NONPOSITIVE)
    refused(lambda: ah.van_der_pol(**{which: v}), which)


@FAST
@given(which=st.sampled_from(["p1", "p2", "q", "omega", "name"]), data=st.data())
def test_duffing_holmes_refuses_bad_input(which, data):
    v = data.draw(BAD_NAME if which == "name" else NONPOSITIVE if which == "omega"
                  else BAD_REAL)
    refused(lambda: ah.duffing_holmes(**{which: v}), which)


@FAST
@given(which=st.sampled_from(["mass", "friction", "length", "inductance", "gravity",
                              "compensation", "name"]), data=st.data())
def test_magnetic_levitation_refuses_bad_input(which, data):
    if which == "name":
        v = data.draw(BAD_NAME)
    elif which == "friction":
        v = data.draw(NEGATIVE)
    else:
        v = data.draw(NONPOSITIVE.filter(lambda x: x is not None))
    refused(lambda: ah.magnetic_levitation(**{which: v}), which)


FJ_ARGS = ["link_inertia", "link_moment", "arm_length", "payload_mass", "payload_swing",
           "payload_frequency", "stiffness", "motor_inertia", "gravity"]


@FAST
@given(which=st.sampled_from(FJ_ARGS + ["name"]), fn=st.sampled_from(["plant", "theta"]),
       data=st.data())
def test_flexible_joint_refuses_bad_input(which, fn, data):
    if which == "name":
        if fn == "theta":
            return
        v = data.draw(BAD_NAME)
    elif which in ("link_moment", "payload_mass", "payload_swing", "payload_frequency"):
        v = data.draw(NEGATIVE)
    else:
        v = data.draw(NONPOSITIVE)
    make = ah.flexible_joint if fn == "plant" else ah.flexible_joint_theta
    refused(lambda: make(**{which: v}), which)


def test_flexible_joint_refuses_a_payload_swing_below_zero_mass():
    refused(lambda: ah.flexible_joint(payload_mass=0.1, payload_swing=0.2), "payload_swing")


@FAST
@given(which=st.sampled_from(["alpha2", "beta", "c1", "c2", "forcing", "frequency", "name"]),
       data=st.data())
def test_chaotic_gyro_refuses_bad_input(which, data):
    v = data.draw(BAD_NAME if which == "name" else NONPOSITIVE if which == "frequency"
                  else BAD_REAL)
    refused(lambda: ah.chaotic_gyro(**{which: v}), which)


@FAST
@given(fn=st.sampled_from([ah.mass_spring_damper_load, ah.van_der_pol_mu,
                           ah.magnetic_levitation_coefficient, ah.flexible_joint_theta()]),
       t=st.one_of(NONFINITE, st.sampled_from(["abc", None, [0.0, NAN], True])))
def test_gallery_profiles_refuse_bad_time(fn, t):
    refused(lambda: fn(t), "t")


@FAST
@given(which=st.sampled_from(["X", "q", "u", "t"]), data=st.data())
def test_TransformedPlant_maps_refuse_bad_input(which, data):
    plant = ah.flexible_joint() if which != "u" else ah.magnetic_levitation()
    n = plant.order         # (n,) or a batch (n, N), N >= 1, are the shapes taken
    bad = data.draw(st.one_of(
        bad_array((n,), ok_shape=lambda s: s == (n,) or (len(s) == 2 and s[0] == n
                                                          and s[1] >= 1)),
        st.sampled_from([None, "x"])))
    if which == "X":
        refused(lambda: plant.to_physical(bad), "X")
    elif which == "q":
        refused(lambda: plant.from_physical(bad), "q")
    elif which == "t":
        refused(lambda: plant.to_physical(np.zeros(4), data.draw(NONFINITE)), "t")
    else:
        refused(lambda: plant.physical_input(data.draw(st.sampled_from([NAN, INF, "a", None])),
                                             [-0.05, 0.0]), "u")


def test_TransformedPlant_refuses_bad_model():
    refused(lambda: ah.TransformedPlant(None, _g, 2, name="p", states=["a", "b"], fg=None,
                                        to_physical=None, from_physical=None,
                                        physical_states=[]), "f")


def test_maglev_current_refuses_a_push():
    """A magnet only pulls: u asking for i^2 < 0 has no current."""
    refused(lambda: ah.magnetic_levitation(compensation=None).physical_input(-1.0), "u")
    refused(lambda: ah.magnetic_levitation().physical_input(-1e3, [-0.05, 0.0]), "u")


BOUND_FACTORIES = {
    ah.mass_spring_damper_bounds: ["m_min", "m_max", "damping", "stiffness", "hardening"],
    ah.van_der_pol_bounds: ["omega", "gain_min"],
    ah.duffing_holmes_bounds: ["cubic"],
    ah.magnetic_levitation_bounds: ["mass", "length", "inductance_min", "gravity",
                                    "compensation"],
    ah.flexible_joint_bounds: ["link_inertia", "arm_length", "payload_mass", "payload_max",
                               "stiffness", "motor_inertia", "gravity"],
    ah.chaotic_gyro_bounds: ["alpha2", "beta", "c1", "c2", "forcing_max"],
}


@FAST
@given(pair=st.sampled_from([(f, a) for f, args in BOUND_FACTORIES.items() for a in args]),
       data=st.data())
def test_plant_library_bounds_refuse_bad_input(pair, data):
    make, which = pair
    allow_zero = which in ("damping", "hardening", "cubic", "payload_mass", "payload_max",
                           "forcing_max") or (which == "stiffness"
                                              and make is ah.mass_spring_damper_bounds)
    if which in ("alpha2", "beta", "c1", "c2"):
        v = data.draw(BAD_REAL)
    elif which == "compensation":
        v = data.draw(NONPOSITIVE.filter(lambda x: x is not None))
    else:
        v = data.draw(NEGATIVE if allow_zero else NONPOSITIVE)
    refused(lambda: make(**{which: v}), which)


def test_plant_library_bounds_refuse_inconsistent_ranges():
    refused(lambda: ah.mass_spring_damper_bounds(m_min=2.0, m_max=1.0), "m_max")
    refused(lambda: ah.flexible_joint_bounds(payload_mass=0.2, payload_max=0.1), "payload_max")


GALLERY_ARGS = ["rho", "r", "Q", "gamma", "delta1", "sigma1", "delta2", "sigma2", "poles",
                "smoothing_floor", "strict", "T", "x0"]


def _bad_gallery_value(which, n, data):
    if which in ("rho", "r", "gamma", "delta1", "delta2", "T"):
        return data.draw(NONPOSITIVE.filter(lambda x: x is not None))
    if which in ("sigma1", "sigma2"):
        return data.draw(NEGATIVE)
    if which == "smoothing_floor":
        return data.draw(st.one_of(NEGATIVE, st.floats(1.01, 1e6)))
    if which == "strict":
        return data.draw(st.sampled_from([None, "yes", 1.5, [True]]))
    if which == "poles":
        return data.draw(st.sampled_from([None, "a", [-1.0], [1.0] * n, [NAN] * n,
                                          [-1.0] * (n + 1)]))
    if which == "Q":
        return data.draw(st.sampled_from([-1.0, 0.0, NAN, "q", None, [1.0] * (n + 1),
                                          -np.eye(n), [[1.0, 2.0], [0.0, 1.0]]]))
    return data.draw(st.sampled_from([None, "x", [NAN] * n, [0.0] * (n + 1)]))


@FEW
@given(task=st.sampled_from(list(ah.gallery.SCENARIOS)), data=st.data())
def test_gallery_tasks_refuse_bad_design_values(task, data):
    make = ah.gallery.SCENARIOS[task]
    args = GALLERY_ARGS if task != "chaotic_gyro" else [
        a for a in GALLERY_ARGS if a not in ("rho", "r", "Q")] + ["drive_x0"]
    which = data.draw(st.sampled_from(args))
    n = 4 if task == "flexible_joint" else 2
    v = _bad_gallery_value("x0" if which == "drive_x0" else which, n, data)
    refused(lambda: make(**{which: v}), which)


@FEW
@given(name=st.sampled_from(["cart", "", "VAN_DER_POL", 3, None, ["duffing_holmes"]]))
def test_gallery_scenario_refuses_unknown_name(name):
    refused(lambda: ah.gallery.scenario(name), "scenario")


def test_every_gallery_callable_is_exercised():
    """A new public function of adaptive_hinf.gallery must get a bad-input test here."""
    with open(__file__) as fh:
        source = fh.read()
    tasks = set(ah.gallery.SCENARIOS.values())
    missing = [n for n in ah.gallery.__all__ if callable(getattr(ah.gallery, n))
               and getattr(ah.gallery, n) not in tasks
               and not re.search(rf"\bah\.gallery\.{re.escape(n)}\b", source)]
    assert not missing, f"gallery callables without a bad-input test: {missing}"


@FAST
@given(x=st.one_of(NONFINITE, NOT_A_NUMBER, st.sampled_from([np.pi, -np.pi, 4.0, -10.0])))
def test_gyro_h_refuses_bad_angles(x):
    """h(x) = (1 - cos x)^2 / sin^3 x of the gyro: finite x in (-pi, pi) only."""
    refused(lambda: ah.gyro_h(x), "x")
    assert ah.gyro_h is ah.plants.gyro_h

# --- sweeps: adaptive_hinf.sweep, its plots, the factories' keywords ----------------------

from adaptive_hinf import sweep as _sweep  # noqa: E402

_CART = "cart_pendulum_case1_rho0.3"


@lru_cache(maxsize=1)
def _small_grid():
    return ah.sweep.grid(_CART, {"rho": [0.3, 1.0], "gamma": [0.5]}, T=0.5, progress=False)


@pytest.mark.parametrize("n", [0, -1, 2.0, True, None, "3"])
def test_monte_carlo_refuses_bad_n(n):
    refused(lambda: ah.sweep.monte_carlo(_CART, n, seed=0, progress=False), "n")


@pytest.mark.parametrize("seed", [-1, 1.5, None, "0", True])
def test_monte_carlo_refuses_bad_seed(seed):
    refused(lambda: ah.sweep.monte_carlo(_CART, 1, seed=seed, progress=False), "seed")


def test_monte_carlo_refuses_unknown_names_and_bad_distributions():
    refused(lambda: ah.sweep.monte_carlo(_CART, 1, 0, perturb={"cart_mass": 1.0},
                                         progress=False), "cart_mass")
    refused(lambda: ah.sweep.monte_carlo(
        _CART, 1, 0, perturb={"initial_state": _sweep.Uniform([0, 0, 0], [1, 1, 1])},
        progress=False), "initial_state")
    refused(lambda: ah.sweep.monte_carlo(
        _CART, 1, 0, perturb={"pole_mass_scale": lambda rng: [1.0, 2.0]}, progress=False),
        "pole_mass_scale")
    refused(lambda: ah.sweep.monte_carlo(
        _CART, 1, 0, perturb={"pole_mass_scale": lambda rng: float("nan")},
        progress=False), "pole_mass_scale")
    refused(lambda: ah.sweep.monte_carlo(
        _CART, 1, 0, perturb={"pole_mass_scale": lambda rng: "big"}, progress=False),
        "pole_mass_scale")
    refused(lambda: ah.sweep.monte_carlo(
        _CART, 1, 0, perturb={"pole_mass_scale": lambda rng: 1 / 0}, progress=False),
        "pole_mass_scale")
    refused(lambda: ah.sweep.monte_carlo(_CART, 1, 0, perturb=[1, 2], progress=False),
            "perturb")


def test_monte_carlo_needs_perturb_for_a_family_without_defaults():
    s = ah.paper.cart_pendulum_scenario()
    s.recipe = ("adaptive_hinf.paper:scenario", {"name": _CART})
    refused(lambda: ah.sweep.monte_carlo(s, 1, 0, progress=False), "perturb")


@pytest.mark.parametrize("kwargs,name", [
    ({"executor": object()}, "executor"), ({"executor": "dask"}, "executor"),
    ({"workers": 0}, "workers"), ({"workers": 1.5}, "workers"),
    ({"workers": 2, "executor": "x"}, "executor"), ({"T": -1.0}, "T"),
    ({"T": NAN}, "T"), ({"T": "20"}, "T"), ({"progress": "yes"}, "progress"),
    ({"resume": True}, "resume"), ({"out": 5}, "out"), ({"max_evaluations": 0},
                                                        "max_evaluations")])
def test_sweeps_refuse_bad_options(kwargs, name):
    refused(lambda: ah.sweep.monte_carlo(_CART, 1, 0, **{"progress": False, **kwargs}),
            name)
    refused(lambda: ah.sweep.grid(_CART, {"gamma": [1.0]}, **{"progress": False, **kwargs}),
            name)


def test_sweeps_refuse_an_existing_out_without_resume(tmp_path):
    path = tmp_path / "s.jsonl"
    path.write_text("not a sweep\n")
    refused(lambda: ah.sweep.grid(_CART, {"gamma": [1.0]}, out=path, progress=False), "out")
    refused(lambda: ah.sweep.grid(_CART, {"gamma": [1.0]}, out=path, resume=True,
                                  progress=False), "out")


def test_grid_refuses_unknown_names_and_bad_values():
    refused(lambda: ah.sweep.grid(_CART, {"gama": [1.0]}, progress=False), "gama")
    refused(lambda: ah.sweep.grid("genesio_tesi", {"rho": [1.0]}, progress=False), "rho")
    refused(lambda: ah.sweep.grid(_CART, {"gamma": []}, progress=False), "gamma")
    refused(lambda: ah.sweep.grid(_CART, {"gamma": 1.0}, progress=False), "gamma")
    refused(lambda: ah.sweep.grid(_CART, {}, progress=False), "values")
    refused(lambda: ah.sweep.grid(_CART, [("gamma", [1.0])], progress=False), "values")
    refused(lambda: ah.sweep.grid(None, {"gamma": [1.0]}, progress=False), "scenario")
    refused(lambda: ah.sweep.grid("nope", {"gamma": [1.0]}, progress=False), "scenario")
    no_recipe = ah.scenario.Scenario("x", None, np.zeros(1), 1.0, (0,), {})
    refused(lambda: ah.sweep.grid(no_recipe, {"gamma": [1.0]}, progress=False), "recipe")


@pytest.mark.parametrize("args,name", [
    ((NAN, 1.0), "low"), ((0.0, INF), "high"), ((1.0, 0.0), "high"),
    (([0.0, 0.0], [1.0]), "shape"), (("a", 1.0), "low"), ((None, 1.0), "low")])
def test_uniform_refuses_bad_bounds(args, name):
    refused(lambda: ah.sweep.Uniform(*args), name)


@pytest.mark.parametrize("args,name", [
    ((0.0, -1.0), "std"), ((NAN, 1.0), "mean"), (([0.0, 0.0], [1.0, 1.0, 1.0]), "std"),
    ((0.0, 1.0, "x"), "low")])
def test_normal_refuses_bad_parameters(args, name):
    refused(lambda: ah.sweep.Normal(*args), name)


def test_sweep_result_methods_refuse_bad_input():
    res = _small_grid()
    refused(lambda: res.column("nope"), "nope")
    refused(lambda: res.summary("median"), "quantiles")
    refused(lambda: res.summary([1.5]), "quantiles")
    refused(lambda: res.to_csv(None), "path")
    refused(lambda: ah.sweep.SweepResult.column(res, 3), "3")
    assert ah.sweep.SweepInterrupted("x", res).result is res
    assert "max_abs_u" in ah.sweep.METRICS and ah.sweep.ERROR_SAMPLES == 201
    assert set(ah.sweep.DEFAULT_PERTURBATIONS) == {
        "adaptive_hinf.paper:cart_pendulum_scenario",
        "adaptive_hinf.paper:genesio_tesi_scenario",
        "adaptive_hinf.comparison:comparison_scenario"}   # registered by comparison


def test_sweep_plots_refuse_bad_input():
    res = _small_grid()
    refused(lambda: ah.plotting.plot_error_envelope(None), "result")
    refused(lambda: ah.plotting.plot_error_envelope(res, quantiles=(0.1, 0.5, 0.9)),
            "quantiles")
    refused(lambda: ah.plotting.plot_error_envelope(res, component=1), "component")
    refused(lambda: ah.plotting.plot_metric_histograms(res, bins=0), "bins")
    refused(lambda: ah.plotting.plot_metric_histograms(res, []), "metrics")
    refused(lambda: ah.plotting.plot_metric_histograms(res, ["nope"]), "nope")
    refused(lambda: ah.plotting.plot_grid_heatmap(res, "max_abs_u", "rho", "delta1"),
            "delta1")
    refused(lambda: ah.plotting.plot_grid_heatmap(res, "max_abs_u", "rho", "rho"), "rho")
    refused(lambda: ah.plotting.plot_grid_heatmap(res, "nope", "rho", "gamma"), "nope")
    refused(lambda: ah.plotting.plot_grid_heatmap(res, "max_abs_u", "rho", "gamma",
                                                  where={"sigma1": 0.1}), "sigma1")
    import matplotlib.pyplot as plt
    plt.close("all")


@pytest.mark.parametrize("kwargs,name", [
    ({"gamma": 0.0}, "gamma"), ({"delta1": -1.0}, "delta1"), ({"sigma2": NAN}, "sigma2"),
    ({"smoothing_floor": 2.0}, "smoothing_floor"), ({"r": 0.0}, "r"),
    ({"poles": (1.0, -1.0)}, "poles"), ({"poles": "abc"}, "poles"),
    ({"K": (-1.0, 2.0)}, "K"), ({"K": (1.0,)}, "K"), ({"poles": (-1, -2), "K": (2, 3)}, "K"),
    ({"P": "lyapunov"}, "P"), ({"P": np.eye(3)}, "P"), ({"P": [[1.0, 0.0], [0.0, 1.0]]}, "P"),
    ({"m_max": -1.0}, "m_max"), ({"cart_mass_mean": 0.0}, "cart_mass_mean"),
    ({"cart_mass_amplitude": 1.5}, "cart_mass_amplitude"),
    ({"cart_mass_frequency": -2.0}, "cart_mass_frequency"),
    ({"pole_mass_scale": -0.5}, "pole_mass_scale"),
    ({"disturbance_amplitude": INF}, "disturbance_amplitude"),
    ({"disturbance_frequency": 0.0}, "disturbance_frequency"),
    ({"initial_state": (2.0, 0.0)}, "initial_state"),
    ({"initial_state": (0.1,)}, "initial_state"), ({"initial_state": None}, "initial_state"),
    ({"strict": "no"}, "strict")])
def test_cart_pendulum_scenario_refuses_bad_keywords(kwargs, name):
    refused(lambda: ah.paper.cart_pendulum_scenario(**kwargs), name)


@pytest.mark.parametrize("kwargs,name", [
    ({"gamma": -1.0}, "gamma"), ({"delta2": 0.0}, "delta2"),
    ({"poles": (-1.0, -2.0)}, "poles"), ({"K": (2.0, 2.0, -2.0)}, "K"),
    ({"W": -np.eye(3)}, "W"), ({"W": np.eye(2)}, "W"), ({"P": "paper", "W": np.eye(3)}, "W"),
    ({"theta_mean": (0.0, 1.0)}, "theta_mean"), ({"theta_amplitude": "x"}, "theta_amplitude"),
    ({"theta_frequency": (-1.0, 1.0, 1.0)}, "theta_frequency"),
    ({"theta_phase": (NAN, 0.0, 0.0)}, "theta_phase"),
    ({"disturbance_frequency": -2.0}, "disturbance_frequency"),
    ({"initial_state": (1.0, 2.0)}, "initial_state"),
    ({"drive_initial_state": (INF, 0.0, 0.0)}, "drive_initial_state"),
    ({"validate": "yes"}, "validate")])
def test_genesio_tesi_scenario_refuses_bad_keywords(kwargs, name):
    refused(lambda: ah.paper.genesio_tesi_scenario(**kwargs), name)


def test_every_public_sweep_callable_is_exercised():
    """A new public function of sweep (or a sweep plot) must get a bad-input test here."""
    source = open(__file__).read()
    public = [f"sweep.{n}" for n in _sweep.__all__ if callable(getattr(_sweep, n))]
    public += [f"plotting.{n}" for n in ("plot_error_envelope", "plot_metric_histograms",
                                         "plot_grid_heatmap")]
    missing = [n for n in public if not re.search(rf"\bah\.{re.escape(n)}\b", source)]
    assert not missing, f"public callables without a bad-input test: {missing}"


def test_register_family_refuses_bad_input():
    cart = "adaptive_hinf.paper:cart_pendulum_scenario"
    refused(lambda: ah.sweep.register_family("no_colon", {}), "factory")
    refused(lambda: ah.sweep.register_family("nowhere.mod:f", {}), "factory")
    refused(lambda: ah.sweep.register_family(cart, [1]), "perturbations")
    refused(lambda: ah.sweep.register_family(cart, {"gama": 1.0}), "gama")
    refused(lambda: ah.sweep.register_family(cart, {}, design_set=5), "design_set")
    refused(lambda: ah.sweep.unregister_family("nowhere.mod:f"), "nowhere.mod:f")


# --- baselines and the non-periodic disturbances -------------------------------------------

def _cart_model():
    return ah.cart_pendulum(cart_mass=1.0, pole_mass=0.3)


@pytest.mark.parametrize("kwargs,name", [
    ({"rms": -1.0}, "rms"), ({"rms": NAN}, "rms"), ({"corner_frequency": 0.0}, "corner_frequency"),
    ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"), ({"seed": True}, "seed"),
    ({"components": 0}, "components"), ({"components": 2.0}, "components"),
    ({"max_frequency": 1.0}, "max_frequency"), ({"max_frequency": INF}, "max_frequency"),
    ({"name": ""}, "name")])
def test_random_disturbance_refuses_bad_input(kwargs, name):
    args = {"rms": 1.0, "corner_frequency": 5.0, "seed": 0, **kwargs}
    refused(lambda: ah.random_disturbance(**args), name)


@pytest.mark.parametrize("kwargs,name", [
    ({"amplitude": INF}, "amplitude"), ({"start_frequency": -1.0}, "start_frequency"),
    ({"stop_frequency": NAN}, "stop_frequency"), ({"duration": 0.0}, "duration"),
    ({"duration": "10"}, "duration")])
def test_chirp_disturbance_refuses_bad_input(kwargs, name):
    args = {"amplitude": 1.0, "start_frequency": 1.0, "stop_frequency": 5.0, "duration": 10.0,
            **kwargs}
    refused(lambda: ah.chirp_disturbance(**args), name)


def test_baseline_blocks_refuse_bad_input():
    reg = ah.baselines.cart_pendulum_regressor()
    ce = ah.baselines.certainty_equivalence_controller
    refused(lambda: ce("cart", P2, kd=1.0, gamma=1.0), "regressor")
    refused(lambda: ce(reg, [[1.0, 2.0], [0.0, 1.0]], kd=1.0, gamma=1.0), "P")
    refused(lambda: ce(reg, np.eye(3), kd=1.0, gamma=1.0), "P")
    refused(lambda: ce(reg, P2, kd=0.0, gamma=1.0), "kd")
    refused(lambda: ce(reg, P2, kd=1.0, gamma=[1.0, -1.0]), "gamma")
    refused(lambda: ce(reg, P2, kd=1.0, gamma=[1.0, 1.0, 1.0]), "gamma")
    refused(lambda: ce(reg, P2, kd=1.0, gamma="1"), "gamma")
    refused(lambda: ah.baselines.cart_pendulum_regressor(length=-1.0), "length")
    refused(lambda: ah.baselines.cart_pendulum_regressor(gravity=NAN), "gravity")
    refused(lambda: ah.baselines.Regressor(5, 2, 2), "function")
    refused(lambda: ah.baselines.Regressor(lambda X, v, s: (0.0, ()), 0, 2), "n_params")
    refused(lambda: ah.baselines.Regressor(lambda X, v, s: (0.0, ()), 1, -2), "order")
    assert ah.baselines.genesio_tesi_regressor().n_params == 3   # takes no arguments
    smc = ah.baselines.sliding_mode_controller
    b = ah.cart_pendulum_bounds()
    good = {"alpha": 0.5, "disturbance_bound": 2.0, "boundary_layer": 0.5}
    refused(lambda: smc(None, P2, **good), "bounds")
    refused(lambda: smc(b, -P2, **good), "P")
    for key, bad in (("alpha", -1.0), ("disturbance_bound", NAN), ("boundary_layer", 0.0),
                     ("eta", 0.0)):
        refused(lambda key=key, bad=bad: smc(b, P2, **{**good, key: bad}), key)
    fl = ah.baselines.feedback_linearizing_controller
    refused(lambda: fl(b, K2), "model")
    refused(lambda: fl(_cart_model(), [2.0, -2.0]), "K")
    refused(lambda: fl(_cart_model(), K3), "K")
    hi = ah.baselines.linear_hinf_controller
    refused(lambda: hi(_cart_model(), K2, rho=0.0), "rho")
    refused(lambda: hi(_cart_model(), K2, rho=0.3, r=-1.0), "r")
    refused(lambda: hi(_cart_model(), K2, rho=0.3, Q=-np.eye(2)), "Q")
    refused(lambda: hi(_cart_model(), K2, rho=0.3, r=10.0), "rho")
    refused(lambda: ah.baselines.frozen_adaptation(name=""), "name")


def test_every_public_baselines_callable_is_exercised():
    """A new public function of baselines must get a bad-input test here."""
    source = open(__file__).read()
    public = [f"baselines.{n}" for n in ah.baselines.__all__
              if callable(getattr(ah.baselines, n)) and n != "BaselineController"]
    missing = [n for n in public if not re.search(rf"\bah\.{re.escape(n)}\b", source)]
    assert not missing, f"public callables without a bad-input test: {missing}"


def test_every_public_comparison_callable_is_exercised():
    """A new public function of comparison must get a bad-input test here."""
    source = open(__file__).read()
    public = [f"comparison.{n}" for n in ah.comparison.__all__
              if callable(getattr(ah.comparison, n))
              and n not in ("ComparisonPlant", "ComparisonBaseline")]
    missing = [n for n in public if not re.search(rf"\bah\.{re.escape(n)}\b", source)]
    assert not missing, f"public callables without a bad-input test: {missing}"


def test_comparison_registries_refuse_bad_entries():
    cart = ah.comparison.PLANTS["cart_pendulum"]
    smc = ah.comparison.BASELINES["sliding_mode"]
    plant = ah.comparison.ComparisonPlant
    base = ah.comparison.ComparisonBaseline
    reg_p, reg_b = ah.comparison.register_plant, ah.comparison.register_baseline

    def like(entry, cls, **changes):
        fields = {f: getattr(entry, f) for f in cls.__dataclass_fields__}
        return cls(**{**fields, **changes})

    refused(lambda: reg_p("cart_pendulum"), "entry")
    refused(lambda: reg_p(like(cart, plant, name="no plant")), "name")
    refused(lambda: reg_p(like(cart, plant, name="x", theorem="sliding_mode")), "theorem")
    refused(lambda: reg_p(like(cart, plant, name="x", scenario=None)), "scenario")
    refused(lambda: reg_p(like(cart, plant, name="x", nominal=1.0)), "nominal")
    refused(lambda: reg_p(like(cart, plant, name="x", disturbances={})), "disturbances")
    refused(lambda: reg_p(like(cart, plant, name="x", initial_state=[0.0])), "initial_state")
    refused(lambda: reg_p(like(cart, plant, name="x", omega=-1.0)), "omega")
    refused(lambda: reg_b(None), "entry")
    refused(lambda: reg_b(like(smc, base, name="theorem1")), "name")
    refused(lambda: reg_b(like(smc, base, name="x", build=3)), "build")
    refused(lambda: reg_b(like(smc, base, name="x", requires=("mass",))), "requires")
    refused(lambda: reg_b(like(smc, base, name="x", requires="alpha")), "requires")
    refused(lambda: reg_b(like(smc, base, name="x", knob=3)), "knob")
    refused(lambda: reg_b(like(smc, base, name="x", tuned_gains={"cart_pendulum": 0.0})),
            "tuned_gains['cart_pendulum']")
    refused(lambda: reg_b(like(smc, base, name="x", knob=None)), "tuned_gains")
    refused(lambda: reg_b(like(smc, base, name="x", design_set=1)), "design_set")
    refused(lambda: ah.comparison.unregister_plant("pendulum"), "pendulum")
    refused(lambda: ah.comparison.unregister_baseline("pid"), "pid")
    assert set(ah.comparison.PLANTS) == {"cart_pendulum", "genesio_tesi"}
    assert "x" not in ah.comparison.BASELINES


@pytest.mark.parametrize("kwargs,name", [
    ({"plant": "pendulum"}, "plant"), ({"controller": "pid"}, "controller"),
    ({"plant": "genesio_tesi", "controller": "theorem1"}, "controller"),
    ({"omega": -1.0}, "omega"), ({"omega": NAN}, "omega"), ({"amplitude": -0.1}, "amplitude"),
    ({"amplitude": 1.0}, "cart_mass_amplitude"), ({"disturbance": "white"}, "disturbance"),
    ({"variation": "wiener"}, "variation"), ({"seed": -3}, "seed"),
    ({"variation": "random", "omega": 0.0}, "omega"),
    ({"pole_mass_scale": 0.0}, "pole_mass_scale"), ({"pole_mass_scale": NAN}, "pole_mass_scale"),
    ({"plant": "genesio_tesi", "controller": "theorem2", "pole_mass_scale": 2.0},
     "pole_mass_scale"),
    ({"u_max": 0.0}, "u_max"), ({"u_max": -INF}, "u_max"), ({"u_max": NAN}, "u_max"),
    ({"u_max": "3"}, "u_max"),
    ({"actuator_lag": 0.0}, "actuator_lag"), ({"actuator_lag": NAN}, "actuator_lag"),
    ({"actuator_lag": -20.0}, "actuator_lag"),
    ({"gains": [1.0]}, "gains"), ({"gains": {"pid": 1.0}}, "gains"),
    ({"gains": {"sliding_mode": 0.0}}, "gains['sliding_mode']"),
    ({"controller": "sliding_mode", "gains": {"sliding_mode": NAN}}, "gains['sliding_mode']"),
    ({"controller": "theorem1", "gain": 2.0}, "gain"),
    ({"controller": "sliding_mode", "gain": 0.0}, "gain"),
    ({"plant": "genesio_tesi", "controller": "theorem2", "variation": "random", "omega": 0.0},
     "omega")])
def test_comparison_scenario_refuses_bad_input(kwargs, name):
    refused(lambda: ah.comparison.comparison_scenario(**kwargs), name)


def test_compare_and_tune_refuse_bad_input():
    cmp = ah.comparison.compare
    refused(lambda: cmp("pendulum"), "plant")
    refused(lambda: cmp("cart_pendulum", controllers="theorem1"), "controllers")
    refused(lambda: cmp("cart_pendulum", controllers=["theorem2"]), "controllers")
    refused(lambda: cmp("cart_pendulum", omega=[]), "omega")
    refused(lambda: cmp("cart_pendulum", omega=[INF]), "omega")
    refused(lambda: cmp("cart_pendulum", disturbance=["noise"]), "disturbance")
    refused(lambda: cmp("cart_pendulum", amplitude=[NAN]), "amplitude")
    refused(lambda: cmp("cart_pendulum", variation=["wiener"]), "variation")
    refused(lambda: cmp("cart_pendulum", pole_mass_scale=[-1.0]), "pole_mass_scale")
    refused(lambda: cmp("cart_pendulum", pole_mass_scale=2.0), "pole_mass_scale")
    refused(lambda: cmp("genesio_tesi", pole_mass_scale=[2.0]), "pole_mass_scale")
    refused(lambda: cmp("cart_pendulum", u_max=0.0), "u_max")
    refused(lambda: cmp("cart_pendulum", actuator_lag=INF), "actuator_lag")
    refused(lambda: cmp("cart_pendulum", gains={"theorem1": 1.0}), "gains")
    refused(lambda: cmp("cart_pendulum", seed=1.5), "seed")
    refused(lambda: cmp("cart_pendulum", omega=[1.0], controllers=["theorem1"],
                        disturbance=["periodic"], T=-1.0), "T")
    refused(lambda: cmp("cart_pendulum", omega=[1.0], controllers=["theorem1"],
                        disturbance=["periodic"], workers=0), "workers")
    tune = ah.comparison.tune
    refused(lambda: tune("cart", "sliding_mode"), "plant")
    refused(lambda: tune("cart_pendulum", "theorem1"), "controller")
    refused(lambda: tune("genesio_tesi", "linear_hinf"), "controller")
    refused(lambda: tune("cart_pendulum", "sliding_mode", grid=[0.0]), "grid")
    refused(lambda: tune("cart_pendulum", "sliding_mode", grid="1"), "grid")
    refused(lambda: tune("cart_pendulum", "sliding_mode", grid=[]), "grid")
    refused(lambda: tune("cart_pendulum", "sliding_mode", target=-1.0, grid=[1.0]), "target")
    refused(lambda: tune("cart_pendulum", "sliding_mode", grid=[1.0], actuator_lag=0.0),
            "actuator_lag")
    res = ah.comparison.ComparisonResult("cart_pendulum", ah.sweep.grid(
        ah.comparison.comparison_scenario(), {"omega": [1.0]}, T=0.5, progress=False))
    assert len(res) == 1


# --- certificates of the baseline controllers -------------------------------------------

@pytest.fixture(scope="module")
def baseline_runs():
    runs = {}
    for c in ("certainty_equivalence", "sliding_mode", "feedback_linearizing", "linear_hinf"):
        s = ah.comparison.comparison_scenario("cart_pendulum", c)
        runs[c] = (s, s.simulate(T=0.5))
    return runs


@pytest.mark.parametrize("controller, kwargs, names", [
    ("certainty_equivalence", dict(alpha=0.5), ("alpha",)),
    ("sliding_mode", dict(alpha=0.5), ("alpha",)),
    ("certainty_equivalence", dict(rho=0.3), ("rho",)),
    ("sliding_mode", dict(Q=np.eye(2)), ("Q",)),
    ("feedback_linearizing", dict(theta=lambda t: [1.0]), ("theta",)),
    ("linear_hinf", dict(theta=lambda t: [1.0]), ("theta",)),
    ("certainty_equivalence", dict(theta=[1.3, 0.3]), ("theta",)),
    ("certainty_equivalence", dict(theta=lambda t: [1.3]), ("theta",)),
    ("certainty_equivalence", dict(theta=lambda t: [1.3, NAN]), ("theta",)),
    ("sliding_mode", dict(theta=lambda t: [0.1, 0.2]), ("theta",)),
    ("sliding_mode", dict(theta="eta"), ("theta",)),
    ("linear_hinf", dict(rho=0.0), ("rho",)),
    ("linear_hinf", dict(rho=NAN), ("rho",)),
    ("linear_hinf", dict(Q=np.eye(3)), ("Q",)),
    ("linear_hinf", dict(Q=-np.eye(2)), ("Q",)),
])
def test_certificates_of_a_baseline_refuse_bad_input(baseline_runs, controller, kwargs, names):
    s, r = baseline_runs[controller]
    refused(lambda: ah.certificates.check(s, r, **kwargs), *names)


def test_certificates_of_a_baseline_need_theta_for_an_unnamed_plant(baseline_runs):
    """A certainty-equivalence loop on a plant given as f, g: theta must be given."""
    s, r = baseline_runs["certainty_equivalence"]
    cart = s.blocks["plant"]
    bare = ah.control_affine_plant(cart.f, cart.g, 2)
    blocks = dict(s.blocks, plant=bare)
    loop = ah.closed_loop(**blocks)
    r2 = ah.simulate(loop, np.linspace(0.0, 0.5, 11), s.initial_state)
    refused(lambda: ah.certificates.check(loop, r2), "theta")


# --- models: families, parameters, time laws, expressions ------------------------------

def _family(**kw):
    args = dict(name="arm", order=2, parameters=[ah.Parameter("k", 1.0)],
                body="f = -k * X[0]\ng = 1.0")
    args.update(kw)
    return ah.PlantFamily(**args)


@pytest.mark.parametrize("kwargs, names", [
    (dict(name="an arm"), ("name",)),
    (dict(order=0), ("order",)),
    (dict(order=2.0), ("order",)),
    (dict(parameters=[1.0]), ("parameters", "Parameter")),
    (dict(body="f = 1.0"), ("f", "g")),
    (dict(body="f = 1.0\ng = 1.0\nx + 1"), ("assign",)),
    (dict(state_units=("m",)), ("state_units",)),
    (dict(stops=(("X.sum() > 1", print),)), ("stop",)),
    (dict(stops=(("X[0] > 1", "message"),)), ("message",)),
])
def test_plant_family_refuses(kwargs, names):
    refused(lambda: _family(**kwargs), *names)


def test_plant_family_plant_refuses_unknown_and_bad_values():
    fam = _family(parameters=[ah.Parameter("k", 1.0, positive=True)])
    refused(lambda: fam.plant(mass=1.0), "mass")
    refused(lambda: fam.plant(k=-1.0), "k")
    refused(lambda: fam.plant(k="1"), "k")
    refused(lambda: fam.plant(name="a.b"), "name")


@pytest.mark.parametrize("args, kwargs, names", [
    (("t", 1.0), {}, ("name",)),
    (("X", 1.0), {}, ("name",)),
    (("sin", 1.0), {}, ("name",)),
    (("_k", 1.0), {}, ("name",)),
    (("k", float("nan")), {}, ("k",)),
    (("k", "1.0"), {}, ("k",)),
    (("k", -1.0), {"positive": True}, ("k",)),
])
def test_parameter_refuses(args, kwargs, names):
    refused(lambda: ah.Parameter(*args, **kwargs), *names)


@pytest.mark.parametrize("args, kwargs, names", [
    ((1.0,), {}, ("expression",)),
    (("t",), {"description": 3}, ("description",)),
    (("a * t",), {}, ("a",)),
    (("t.real",), {}, ("Attribute",)),
    (("open(t)",), {}, ("open",)),
    (("t ** k",), {"k": float("inf")}, ("k",)),
    (("t",), {"sin": 1.0}, ("reserved",)),
    (("(t",), {}, ("expression",)),
])
def test_time_law_refuses(args, kwargs, names):
    refused(lambda: ah.TimeLaw(*args, **kwargs), *names)


@pytest.mark.parametrize("args, names", [
    ((float("nan"), 1.0, 1.0), ("mean",)),
    ((0.0, "1", 1.0), ("amplitude",)),
    ((0.0, 1.0, float("inf")), ("frequency",)),
    ((0.0, 1.0, 1.0, None), ("phase",)),
])
def test_sinusoid_law_refuses(args, names):
    refused(lambda: ah.sinusoid_law(*args), *names)


def test_register_family_refuses_what_is_not_a_family():
    refused(lambda: ah.register_family("cart_pendulum"), "family")
    refused(lambda: ah.unregister_family("cart_pendulums"), "cart_pendulums")


@pytest.mark.parametrize("n", [0, -1, 1.5, True, "2"])
def test_state_symbols_refuses(n):
    pytest.importorskip("sympy")
    refused(lambda: ah.state_symbols(n), "number of states")


def test_expression_plants_and_bounds_refuse_foreign_symbols():
    sp = pytest.importorskip("sympy")
    X, t = ah.state_symbols(2)
    y = sp.Symbol("y", real=True)
    refused(lambda: ah.control_affine_plant(X[0] * y, 1, n=2), "y")
    refused(lambda: ah.UncertaintyBounds(X[0], [X[1], X[0]], 1, n_params=1), "n_params")
    refused(lambda: ah.control_affine_plant(X[0], 1, n=2, theta=3.0), "theta")


# --- the design assistant ---------------------------------------------------------------

@pytest.mark.parametrize("call, names", [
    (lambda: design.sliding_surface_roots([[1.0]]), ("P",)),
    (lambda: design.sliding_surface_roots([[1.0, 0.0], [0.0, 0.0]]), ("P",)),
    (lambda: design.sliding_surface_roots("P"), ("P",)),
    (lambda: design.design_report(None), ("scenario",)),
    (lambda: design.autodesign(None, None, None), ("plant",)),
])
def test_the_design_assistant_refuses_bad_input(call, names):
    refused(call, *names)
