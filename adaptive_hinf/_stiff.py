"""A compiled stiff integrator: variable-order, variable-step BDF (NDF form).

Used by :func:`adaptive_hinf.simulate` with ``integrator='compiled'`` and by the
ensembles of :mod:`adaptive_hinf.sweep` (``engine='ensemble'``): the stepping
loop, the error control and the sampling at the output times run in numba, so
no Python runs between two steps (``scipy.integrate.odeint`` calls a compiled
right-hand side through Python at every evaluation).

Why a method of its own: the loops are stiff (the robust terms' slope near
s = 0 grows as ``delta_i e^{-sigma_i t}`` shrinks, fast observers, actuator
lags), which rules out explicit Runge-Kutta (20-30 times the evaluations of
LSODA on the cart-pendulum, ``benchmarks/solvers.py``); of the libraries that
step inside compiled code, numbalsoda needs a Fortran compiler to install,
CyRK is explicit only, and diffrax needs every block written for JAX (the
toolbox's templates are scalar code with branches, compiled by numba).

The method is the one of MATLAB's ``ode15s`` and scipy's ``BDF`` (Shampine and
Reichelt, "The MATLAB ODE suite", SIAM J. Sci. Comput. 18, 1997): backward
differentiation formulas of orders 1 to 5 with the numerical differentiation
formulas' ``kappa`` coefficients, the solution history held as backward
differences rescaled on a change of step, a simplified Newton iteration on
``I - c J`` with ``J`` by forward differences (evaluated again only when the
iteration fails to converge), the local error from the corrector's
correction, and the order raised or lowered after ``order + 1`` equal steps,
whichever allows the largest step.  Output samples come from the
interpolating polynomial of the accepted step, so the step is never cut to
meet an output time.

Every function takes the loop's derivative as its first argument,
``deriv(t, x, k, dx)``: it writes the derivative into ``dx``, counts itself in
``k[K_COUNT]``, and on a stop (its budget ``k[K_BUDGET]`` used up, a block's
declared stop, a non-finite derivative) writes the code into ``k[K_ERROR]``
and returns; every caller checks ``k[K_ERROR]`` after each call (the indices
of :mod:`adaptive_hinf._errors`).  :func:`solve` integrates one
run, :func:`solve_many` a batch of runs over the machine's cores.

Status codes (``info[0]``): 0 the horizon reached, 1 a stop recorded in
``k``, 2 the step size fell below the spacing of floating-point numbers at
``t``, 3 the Newton matrix was singular at the smallest step.
"""

from __future__ import annotations

import numpy as np
from numba import float64, int64, njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic

from ._errors import K_ERROR

MAX_ORDER = 5
#: NDF coefficients of Klopfenstein and Shampine (order 0 unused; order 5 is BDF5)
_KAPPA = (0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0)
#: gamma_q = 1 + 1/2 + ... + 1/q
_GAMMA = tuple(float(sum(1.0 / j for j in range(1, q + 1))) for q in range(MAX_ORDER + 1))
_ALPHA = tuple((1.0 - kap) * gam for kap, gam in zip(_KAPPA, _GAMMA, strict=True))
_ERROR_CONST = tuple(kap * gam + 1.0 / (q + 1)
                     for q, (kap, gam) in enumerate(zip(_KAPPA, _GAMMA, strict=True)))
_EPS = float(np.finfo(float).eps)
_NEWTON_MAXITER = 4
#: the corrector's convergence test, in units of the error test's tolerance,
#: with the convergence rate carried over from step to step (CVODE's crate)
_NEWTON_TOL = 0.03
_CRDOWN = 0.3
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_SAFETY = 0.9
#: ``info`` fields: status, steps, Jacobian evaluations, LU factorisations,
#: rejected steps, time reached, last step size
INFO_SIZE = 7
#: numba signature of a loop's ``deriv(t, x, k, dx)``
DERIV_SIGNATURE = types.void(float64, float64[::1], float64[::1], float64[::1])
_DERIV = types.FunctionType(DERIV_SIGNATURE)
_VECTOR, _MATRIX = float64[::1], float64[:, ::1]


@intrinsic
def _borrowed(typingctx, arr):
    """``arr`` without its owner: the same data and shape, no reference
    counting.  Each use of an owned array in compiled code counts its
    references with atomic operations (half the time of a run here, and
    contended between the cores of an ensemble); the owners (the caller's
    arrays) outlive every call of :func:`solve`."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(signature.args[0])(context, builder, args[0])
        out = context.make_array(signature.return_type)(context, builder)
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        out.nitems = src.nitems
        out.itemsize = src.itemsize
        out.data = src.data
        out.shape = src.shape
        out.strides = src.strides
        return out._getvalue()

    return arr(arr), codegen


@njit(cache=True)
def work_size(n: int) -> int:
    """The length of :func:`solve`'s float scratch for ``n`` states."""
    return 27 * n + 2 * n * n + 2 * (MAX_ORDER + 1) ** 2 + (MAX_ORDER + 1) ** 3


@njit(cache=True, error_model="numpy", inline="always")
def _mean_square(v, inverse):
    """The mean of ``(v * inverse)^2``: the square of the scaled RMS norm (the
    Newton iteration and the error test compare squares, with no square root
    and one reciprocal of the scale per step)."""
    s = 0.0
    for i in range(v.size):
        q = v[i] * inverse[i]
        s += q * q
    return s / v.size


@njit(cache=True, error_model="numpy", inline="always")
def _rms(v, scale):
    s = 0.0
    for i in range(v.size):
        q = v[i] / scale[i]
        s += q * q
    return np.sqrt(s / v.size)


@njit(cache=True, error_model="numpy", inline="always")
def _lu_factor(a, piv):
    """In-place LU with partial pivoting, the reciprocals of the pivots on the
    diagonal; False if a pivot is zero."""
    n = a.shape[0]
    for j in range(n):
        p = j
        big = abs(a[j, j])
        for i in range(j + 1, n):
            if abs(a[i, j]) > big:
                big = abs(a[i, j])
                p = i
        piv[j] = p
        if big == 0.0:
            return False
        if p != j:
            for c in range(n):
                tmp = a[j, c]
                a[j, c] = a[p, c]
                a[p, c] = tmp
        inv = 1.0 / a[j, j]
        for i in range(j + 1, n):
            a[i, j] *= inv
            lij = a[i, j]
            if lij != 0.0:
                for c in range(j + 1, n):
                    a[i, c] -= lij * a[j, c]
        a[j, j] = inv                 # the solve multiplies by it
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _lu_solve(lu, piv, b):
    """Solve in place: b <- A^{-1} b."""
    n = lu.shape[0]
    for j in range(n):
        p = piv[j]
        if p != j:
            tmp = b[j]
            b[j] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for c in range(i):
            s -= lu[i, c] * b[c]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for c in range(i + 1, n):
            s -= lu[i, c] * b[c]
        b[i] = s * lu[i, i]


@njit(cache=True, error_model="numpy", inline="always")
def _unit_tables(u):
    """``u[q]``: the matrix R(q, 1) of :func:`_change_d` for each order q."""
    for q in range(1, MAX_ORDER + 1):
        for j in range(q + 1):
            u[q, 0, j] = 1.0
        for i in range(1, q + 1):
            for j in range(q + 1):
                u[q, i, j] = 0.0 if j == 0 else u[q, i - 1, j] * (i - 1.0 - j) / i


@njit(cache=True, error_model="numpy", inline="always")
def _change_d(d, order, factor, r, u, ru, tmp):
    """Rescale the backward differences d[:order + 1] to the step h * factor:
    D <- (R U)^T D with R = R(order, factor), U = R(order, 1) (``u[order]``)."""
    q = order + 1
    for j in range(q):
        r[0, j] = 1.0
    for i in range(1, q):
        inv = 1.0 / i
        for j in range(q):
            r[i, j] = 0.0 if j == 0 else r[i - 1, j] * (i - 1.0 - factor * j) * inv
    for i in range(q):
        for j in range(q):
            s = 0.0
            for m in range(q):
                s += r[i, m] * u[order, m, j]
            ru[i, j] = s
    n = d.shape[1]
    for j in range(q):
        for c in range(n):
            s = 0.0
            for i in range(q):
                s += ru[i, j] * d[i, c]
            tmp[j, c] = s
    for j in range(q):
        for c in range(n):
            d[j, c] = tmp[j, c]


@njit(cache=True, error_model="numpy", inline="always")
def _jacobian(deriv, t, y, f0, k, jac, work, fwork):
    """Forward differences; False if a stop was recorded."""
    n = y.size
    for j in range(n):
        work[j] = y[j]
    for j in range(n):
        h = np.sqrt(_EPS) * max(abs(y[j]), 1e-3)
        yj = y[j]
        work[j] = yj + h
        h = work[j] - yj
        deriv(t, work, k, fwork)
        if k[K_ERROR] != 0.0:
            return False
        for i in range(n):
            jac[i, j] = (fwork[i] - f0[i]) / h
        work[j] = yj
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _newton_matrix(jac, c, lu, piv):
    n = jac.shape[0]
    for i in range(n):
        for j in range(n):
            lu[i, j] = -c * jac[i, j]
        lu[i, i] += 1.0
    return _lu_factor(lu, piv)


@njit(cache=True, error_model="numpy", inline="always")
def _stopped(info, t):
    """A stop recorded in ``k`` by the right-hand side: status 1 at ``t``."""
    info[0] = 1.0
    info[5] = t


@njit(types.void(_DERIV, _VECTOR, _VECTOR, _VECTOR, float64, float64, float64, _MATRIX,
                 _VECTOR, _VECTOR, _VECTOR, int64[::1]),
      cache=True, error_model="numpy")
def solve(deriv, ts, x0, k, rtol, atol, max_step, xs, info, end, scratch, iscratch):
    """Integrate from ``ts[0]`` (state ``x0``) to ``ts[-1]``, writing the state
    at every ``ts[i]`` into ``xs[i]``; ``info`` receives the status and counts
    (see the module docstring), ``end`` the state at the time reached
    (``info[5]``): ``ts[-1]``, or where a failure stopped the run (``xs``
    then holds the samples up to there; a stop's own time and state are in
    ``k``).  ``scratch`` (:func:`work_size` floats) and ``iscratch`` (n
    integers) hold the working arrays.  Every array is used through
    :func:`_borrowed`."""
    ts, x0, k, xs, info = _borrowed(ts), _borrowed(x0), _borrowed(k), _borrowed(xs), \
        _borrowed(info)
    w, piv = _borrowed(scratch), _borrowed(iscratch)
    n = x0.size
    nt = ts.size
    if (scratch.size < work_size(n) or iscratch.size < n or end.size < n or xs.shape[0] != nt
            or xs.shape[1] != n or k.size < 4 + n or info.size < INFO_SIZE or nt < 1):
        raise ValueError("solve: an array of the wrong size (the views are not checked)")
    t0 = ts[0]
    t_end = ts[nt - 1]
    for i in range(INFO_SIZE):
        info[i] = 0.0
    y = _borrowed(end)
    for c in range(n):
        y[c] = x0[c]
        xs[0, c] = y[c]
    f, scale, y1, f1 = w[0:n], w[n:2 * n], w[2 * n:3 * n], w[3 * n:4 * n]
    work, fwork, y_pred, psi = w[4 * n:5 * n], w[5 * n:6 * n], w[6 * n:7 * n], w[7 * n:8 * n]
    dsum, dy, ynew, err = w[8 * n:9 * n], w[9 * n:10 * n], w[10 * n:11 * n], w[11 * n:12 * n]
    q_max = MAX_ORDER + 3
    p1 = MAX_ORDER + 1
    d = w[12 * n:20 * n].reshape((q_max, n))
    tmp = w[20 * n:26 * n].reshape((p1, n))
    at = 26 * n
    jac = w[at:at + n * n].reshape((n, n))
    lu = w[at + n * n:at + 2 * n * n].reshape((n, n))
    at += 2 * n * n
    r = w[at:at + p1 * p1].reshape((p1, p1))
    ru = w[at + p1 * p1:at + 2 * p1 * p1].reshape((p1, p1))
    at += 2 * p1 * p1
    u = w[at:at + p1 * p1 * p1].reshape((p1, p1, p1))
    for i in range(at, at + p1 * p1 * p1):
        w[i] = 0.0
    at += p1 * p1 * p1
    inv = w[at:at + n]               # 1 / scale
    deriv(t0, y, k, f)
    if k[K_ERROR] != 0.0:
        _stopped(info, t0)
        return
    for c in range(n):
        scale[c] = atol + rtol * abs(y[c])
    # initial step (Hairer, Norsett and Wanner, Sect. II.4), for an order-1 method
    d0 = _rms(y, scale)
    d1 = _rms(f, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_end - t0)
    for c in range(n):
        y1[c] = y[c] + h0 * f[c]
    deriv(t0 + h0, y1, k, f1)
    if k[K_ERROR] != 0.0:
        _stopped(info, t0)
        return
    for c in range(n):
        f1[c] = f1[c] - f[c]
    d2 = _rms(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.5
    h = min(100.0 * h0, h1, max_step, t_end - t0)

    for i in range(q_max):
        for c in range(n):
            d[i, c] = 0.0
    for c in range(n):
        d[0, c] = y[c]
        d[1, c] = f[c] * h
    _unit_tables(u)
    if not _jacobian(deriv, t0, y, f, k, jac, work, fwork):
        _stopped(info, t0)
        return
    info[2] += 1.0
    jac_current = True
    lu_valid = False
    order = 1
    n_equal = 0
    n_iter = 0
    error_sq = 0.0                   # the squares of the error's and the corrections'
    crate_sq = 1.0                   # norms, and of the convergence rate
    safety = _SAFETY
    t = t0
    newton_tol_sq = _NEWTON_TOL * _NEWTON_TOL
    i_out = 1
    while i_out < nt:
        # one step of size h from t, retried with smaller steps until accepted
        accepted = False
        while not accepted:
            if h < 10.0 * _EPS * max(abs(t), 1.0):
                info[0] = 2.0
                info[5] = t
                info[6] = h
                return
            t_new = t + h
            if t_new > t_end:
                t_new = t_end
                _change_d(d, order, (t_new - t) / h, r, u, ru, tmp)
                h = t_new - t
                n_equal = 0
                lu_valid = False
            c_newton = h / _ALPHA[order]
            for c in range(n):
                s = 0.0
                for i in range(order + 1):
                    s += d[i, c]
                y_pred[c] = s
                s = 0.0
                for i in range(1, order + 1):
                    s += _GAMMA[i] * d[i, c]
                psi[c] = s / _ALPHA[order]
                inv[c] = 1.0 / (atol + rtol * abs(y_pred[c]))
            converged = False
            while True:
                if not lu_valid:
                    info[3] += 1.0
                    if not _newton_matrix(jac, c_newton, lu, piv):
                        break              # singular: treated as non-convergence
                    lu_valid = True
                    crate_sq = 1.0
                # simplified Newton iteration on the corrector
                for c in range(n):
                    ynew[c] = y_pred[c]
                    dsum[c] = 0.0
                dy_sq_old = -1.0
                converged = False
                n_iter = 0
                for it in range(_NEWTON_MAXITER):
                    n_iter = it + 1
                    deriv(t_new, ynew, k, fwork)
                    if k[K_ERROR] != 0.0:
                        _stopped(info, t)
                        return
                    for c in range(n):
                        dy[c] = c_newton * fwork[c] - psi[c] - dsum[c]
                    _lu_solve(lu, piv, dy)
                    dy_sq = _mean_square(dy, inv)
                    if dy_sq_old > 0.0:
                        rate_sq = dy_sq / dy_sq_old
                        if rate_sq >= 1.0:
                            break
                        crate_sq = max(_CRDOWN * _CRDOWN * crate_sq, rate_sq)
                    for c in range(n):
                        ynew[c] += dy[c]
                        dsum[c] += dy[c]
                    if dy_sq * min(1.0, crate_sq) < newton_tol_sq:
                        converged = True
                        break
                    dy_sq_old = dy_sq
                if converged:
                    break
                if not jac_current:
                    deriv(t_new, y_pred, k, f)
                    if k[K_ERROR] != 0.0 or not _jacobian(deriv, t_new, y_pred, f, k, jac, work,
                                                    fwork):
                        _stopped(info, t)
                        return
                    info[2] += 1.0
                    jac_current = True
                    lu_valid = False
                    continue
                break
            if converged:
                for c in range(n):
                    inv[c] = 1.0 / (atol + rtol * abs(ynew[c]))
                    err[c] = _ERROR_CONST[order] * dsum[c]
                error_sq = _mean_square(err, inv)
                # fewer Newton iterations allow a bolder step
                safety = _SAFETY * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + n_iter)
                accepted = error_sq <= 1.0
                if not accepted:
                    factor = max(_MIN_FACTOR, safety * error_sq ** (-0.5 / (order + 1)))
            else:
                factor = 0.5
            if not accepted:      # the same step again, smaller
                h *= factor
                _change_d(d, order, factor, r, u, ru, tmp)
                n_equal = 0
                lu_valid = False
                info[4] += 1.0
        # accept: update the differences
        info[1] += 1.0
        n_equal += 1
        t = t_new
        for c in range(n):
            y[c] = ynew[c]
            d[order + 2, c] = dsum[c] - d[order + 1, c]
            d[order + 1, c] = dsum[c]
        for i in range(order, -1, -1):
            for c in range(n):
                d[i, c] += d[i + 1, c]
        jac_current = False
        # samples in (t_old, t] from the step's interpolating polynomial
        while i_out < nt and ts[i_out] <= t:
            tq = ts[i_out]
            if tq == t:
                for c in range(n):
                    xs[i_out, c] = y[c]
            else:
                for c in range(n):
                    work[c] = d[0, c]
                p = 1.0
                for j in range(1, order + 1):
                    p *= (tq - (t - (j - 1) * h)) / (j * h)
                    for c in range(n):
                        work[c] += d[j, c] * p
                for c in range(n):
                    xs[i_out, c] = work[c]
            i_out += 1
        if t >= t_end:
            break
        # order and step for the next step, after order + 1 equal steps
        if n_equal < order + 1:
            continue
        for c in range(n):
            scale[c] = atol + rtol * abs(y[c])
        if order > 1:
            for c in range(n):
                fwork[c] = _ERROR_CONST[order - 1] * d[order, c]
            e_m = _rms(fwork, scale)
        else:
            e_m = np.inf
        if order < MAX_ORDER:
            for c in range(n):
                fwork[c] = _ERROR_CONST[order + 1] * d[order + 2, c]
            e_p = _rms(fwork, scale)
        else:
            e_p = np.inf
        f_m = e_m ** (-1.0 / order) if e_m > 0.0 else np.inf
        f_c = error_sq ** (-0.5 / (order + 1)) if error_sq > 0.0 else np.inf
        f_p = e_p ** (-1.0 / (order + 2)) if e_p > 0.0 else np.inf
        if e_m == np.inf:
            f_m = 0.0
        if e_p == np.inf:
            f_p = 0.0
        best = f_c
        delta = 0
        if f_m > best:
            best = f_m
            delta = -1
        if f_p > best:
            best = f_p
            delta = 1
        order += delta
        factor = min(_MAX_FACTOR, safety * best)
        if h * factor > max_step:
            factor = max_step / h
        h *= factor
        _change_d(d, order, factor, r, u, ru, tmp)
        n_equal = 0
        lu_valid = False
    info[0] = 0.0
    info[5] = t
    info[6] = h


def _solve_many(deriv, ts, x0s, ks, rtol, atol, max_step, xs, infos, ends, scratch,
                iscratch):
    for r in prange(x0s.shape[0]):
        solve(deriv, ts, x0s[r], ks[r], rtol, atol, max_step, xs[r], infos[r], ends[r],
              scratch[r], iscratch[r])


_MANY: list = []


def solve_many(deriv, ts, x0s, ks, rtol, atol, max_step, xs, infos, ends) -> None:
    """:func:`solve` for every row of ``x0s`` and ``ks`` (one run each), the runs
    spread over the machine's cores; ``xs[r]``, ``infos[r]`` and ``ends[r]`` (the
    state at the time reached) receive run r's.  Compiled (or loaded from
    numba's cache) on the first call, so that single runs do not wait for it."""
    if not _MANY:
        _MANY.append(njit(types.void(_DERIV, _VECTOR, _MATRIX, _MATRIX, float64, float64,
                                     float64, float64[:, :, ::1], _MATRIX, _MATRIX, _MATRIX,
                                     int64[:, ::1]),
                          cache=True, parallel=True)(_solve_many))
    runs, n = x0s.shape
    scratch = np.empty((runs, work_size(n)))
    iscratch = np.empty((runs, n), dtype=np.int64)
    _MANY[0](deriv, ts, x0s, ks, rtol, atol, max_step, xs, infos, ends, scratch, iscratch)
