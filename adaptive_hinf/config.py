"""Default values of the toolbox's settings, in python-control's manner.

The dictionary :data:`defaults` holds the values a function uses where its
caller leaves a setting out (python-control's ``control.config.defaults``
does the same for that package).  A function reads them when it is called,
so a changed value takes effect on the next call; :func:`reset_defaults`
restores them all.  A changed value is checked where it is used: a value of
the wrong kind stops that call with a :class:`ValueError` naming the key.

The keys of :func:`~adaptive_hinf.simulate` are:

``'simulate.method'`` : str, ``'LSODA'``
    The :func:`scipy.integrate.solve_ivp` method.  LSODA was chosen by
    measurement (``python benchmarks/solvers.py``, rtol 1e-6, atol 1e-9,
    every paper scenario): the smoothing terms ``delta_i e^{-sigma_i t}``
    shrink and the loop stiffens, so the explicit methods need far more
    evaluations: on the cart-pendulum (20 s) RK45, python-control's default,
    needed 90k-153k, DOP853 110k-164k and RK23 63k-98k against 3.5k-5.2k for
    LSODA, and on Genesio-Tesi (60 s) all three had not finished after 10^6
    against 11.9k-14.6k for LSODA.  BDF needed about as many evaluations as
    LSODA but took 2-4 times as long, Radau twice as many.  Against a Radau
    reference at rtol 1e-10, LSODA's largest state error was 2e-6 to 1.4e-5
    on the cart-pendulum and 8e-4 to 1.4e-3 on Genesio-Tesi.
``'simulate.rtol'``, ``'simulate.atol'`` : float, 1e-6 and 1e-9
    The tolerances of the ``solve_ivp`` integrator.
``'simulate.odeint_rtol'``, ``'simulate.odeint_atol'`` : float, 2e-7 and 1e-9
    The tolerances of the ``odeint`` and ``numba`` integrators: tighter than
    ``solve_ivp``'s, so that the largest state error of ``odeint`` against a
    Radau reference (rtol 1e-10) is no larger than ``solve_ivp``'s at its
    defaults on any paper scenario (``python benchmarks/bench_simulate.py
    --accuracy``).
``'simulate.compiled_rtol'``, ``'simulate.compiled_atol'`` : float, 1e-8 and 1e-9
    The tolerances of the ``compiled`` integrator (the compiled BDF): its
    largest state error against a Radau reference (rtol 1e-10) is no larger
    than the ``odeint`` path's at its defaults on any paper scenario or
    gallery task (``python benchmarks/bench_compiled.py``: 2.7 to 24 times
    below).
``'simulate.integrator'`` : str, ``'auto'``
    The integration loop, one of :data:`INTEGRATORS`.
``'simulate.npoints'`` : int, 2001
    The number of uniform samples on [0, T] when a continuous-time loop is
    given a horizon T (also the samples of
    :meth:`adaptive_hinf.scenario.Scenario.simulate`).
``'simulate.max_evaluations'`` : int, 2,000,000
    The budget of right-hand-side evaluations (about half a minute): a solver
    grinding through a nearly discontinuous law is stopped with a
    :class:`~adaptive_hinf.SimulationError` naming the time, the cause and the
    remedy instead of running for hours.  The paper's scenarios need at most
    0.8 million for 1000 s.

The key of :func:`~adaptive_hinf.sweep.monte_carlo` and
:func:`~adaptive_hinf.sweep.grid` is:

``'sweep.ensemble_chunk'`` : int, 128
    The runs integrated per compiled call of ``engine='ensemble'`` (their
    records are written when the chunk is done, so ``out=`` and ``resume``
    lose at most this many runs).

For example, fewer samples for every later horizon, until the defaults are
reset:

>>> import adaptive_hinf as ah
>>> ah.config.defaults['simulate.odeint_rtol']
2e-07
>>> ah.config.defaults['simulate.npoints'] = 101
>>> s = ah.paper.cart_pendulum_scenario(case=1, rho=1.0)
>>> s.simulate(T=0.5).time.size
101
>>> ah.config.reset_defaults()
>>> s.simulate(T=0.5).time.size
2001
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Any

from ._checks import check_integer

__all__ = ["defaults", "reset_defaults", "get_default", "INTEGRATORS"]

#: The integrators of :func:`~adaptive_hinf.simulate`: ``'auto'``
#: (``'odeint'`` unless a ``method`` other than LSODA or ``solve_ivp`` options
#: are given, then ``'solve_ivp'``), ``'odeint'``, ``'solve_ivp'``,
#: ``'numba'`` and ``'compiled'``.
INTEGRATORS = ("auto", "odeint", "solve_ivp", "numba", "compiled")

_SIMULATE_DEFAULTS = {
    "simulate.method": "LSODA",
    "simulate.rtol": 1e-6,
    "simulate.atol": 1e-9,
    "simulate.odeint_rtol": 2e-7,
    "simulate.odeint_atol": 1e-9,
    "simulate.compiled_rtol": 1e-8,
    "simulate.compiled_atol": 1e-9,
    "simulate.integrator": "auto",
    "simulate.npoints": 2001,
    "simulate.max_evaluations": 2_000_000,
    "sweep.ensemble_chunk": 128,
}

#: The toolbox's default settings, by key ``'<function>.<setting>'``.
#:
#: The keys, their values and meanings are listed in :mod:`adaptive_hinf.config`;
#: a function reads them at each call, and checks a value where it uses it.
#:
#: See Also
#: --------
#: adaptive_hinf.config.reset_defaults : restores the initial values.
#: adaptive_hinf.config.get_default : the value of one key, checked.
#:
#: Examples
#: --------
#: >>> import adaptive_hinf as ah
#: >>> ah.config.defaults['simulate.rtol']
#: 1e-06
defaults: dict[str, Any] = dict(_SIMULATE_DEFAULTS)


def reset_defaults() -> None:
    """Restore every default setting to its initial value.

    Keys added to :data:`defaults` are removed, and removed ones restored.

    See Also
    --------
    adaptive_hinf.config.defaults : the settings and their values.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.config.defaults['simulate.rtol'] = 1e-8
    >>> ah.config.reset_defaults()
    >>> ah.config.defaults['simulate.rtol']
    1e-06
    """
    defaults.clear()
    defaults.update(_SIMULATE_DEFAULTS)


def _is_integer(value) -> bool:
    try:
        check_integer(value, "value")
    except ValueError:
        return False
    return True


def _tolerance(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value) and float(value) > 0)


#: what a valid value of each key is: (test, description)
_VALID: dict[str, tuple[Callable[[Any], bool], str]] = {
    "simulate.method": (lambda v: isinstance(v, str) and bool(v), "a solve_ivp method name"),
    "simulate.rtol": (_tolerance, "a finite number > 0"),
    "simulate.atol": (_tolerance, "a finite number > 0"),
    "simulate.odeint_rtol": (_tolerance, "a finite number > 0"),
    "simulate.odeint_atol": (_tolerance, "a finite number > 0"),
    "simulate.compiled_rtol": (_tolerance, "a finite number > 0"),
    "simulate.compiled_atol": (_tolerance, "a finite number > 0"),
    "simulate.integrator": (lambda v: isinstance(v, str) and v in INTEGRATORS,
                            f"one of {INTEGRATORS}"),
    "simulate.npoints": (lambda v: _is_integer(v) and v >= 2, "an integer >= 2"),
    "simulate.max_evaluations": (lambda v: _is_integer(v) and v >= 1, "an integer >= 1"),
    "sweep.ensemble_chunk": (lambda v: _is_integer(v) and v >= 1, "an integer >= 1"),
}


def get_default(key: str) -> Any:
    """The current value of a default setting, checked.

    Parameters
    ----------
    key : str
        A key of :data:`defaults`, e.g. ``'simulate.rtol'``.

    Returns
    -------
    object
        ``defaults[key]``.

    Raises
    ------
    ValueError
        If ``key`` is not a setting of the toolbox or is missing from
        :data:`defaults`, or its value is not valid for it (e.g. a tolerance
        that is not a positive number); the message names the key.

    See Also
    --------
    adaptive_hinf.config.reset_defaults : restores the initial values.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.config.get_default('simulate.max_evaluations')
    2000000
    >>> ah.config.defaults['simulate.max_evaluations'] = 0
    >>> ah.config.get_default('simulate.max_evaluations')
    Traceback (most recent call last):
    ...
    ValueError: config.defaults['simulate.max_evaluations'] must be an integer >= 1, got 0
    >>> ah.config.reset_defaults()
    """
    if key not in _VALID:
        raise ValueError(f"{key!r} is not a setting of adaptive_hinf.config; the settings "
                         f"are {sorted(_VALID)}")
    if key not in defaults:
        raise ValueError(f"config.defaults[{key!r}] is missing (reset_defaults() restores it)")
    value = defaults[key]
    valid, what = _VALID[key]
    if not valid(value):
        raise ValueError(f"config.defaults[{key!r}] must be {what}, got {value!r}")
    return value
