"""Controller blocks of Theorems 1 and 2.

Both are static blocks with inputs ``x[0..n-1]`` (plant state), ``yr[0..n]``
(reference and its derivatives) and ``alpha_hat`` (the adaptation state), and
outputs

* ``u``: the control law (7);
* ``s``: ``B^T P E``;
* ``phi_s_norm``: ``||phi(X) B^T P E||`` (Theorem 1) or
  ``||phi_a(X) B^T P E||`` (Theorem 2), which the adaptation law integrates.

With ``E = X - [yr, ..., yr^(n-1)]`` and ``M(X) = L(X) - yr^(n) + K^T E``
the law is::

    u = -1/b(X) [ M^2 s / (|M s| + delta1 e^{-sigma1 t}) + u_a + u_r ]      (7)

where Theorem 1 uses ``u_r = s/(2r)`` (8) and
``u_a = alpha_hat^2 phi^T phi s / (||phi s|| alpha_hat + delta2 e^{-sigma2 t})`` (9),
and Theorem 2 uses ``u_r = 0`` and the same ``u_a`` with the augmented
regressor ``phi_a = [phi; 1]`` (19).

The two laws are entries of a registry of laws (:class:`TrackingLaw`,
:func:`register_law`): each entry gives the law's robust term ``u_r``, its
regressor (``phi`` or ``[phi; 1]``) and its own parameters, and its
``kind``, the name every block built with it carries (``'hinf'`` for
Theorem 1, ``'adaptive'`` for Theorem 2), by which
:func:`adaptive_hinf.certificates.check` finds the block's certificate.
A law of the same form (7) registered from outside the toolbox builds its
blocks with :class:`TrackingController` too.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ._checks import DOMAIN_ERRORS as _DOMAIN_ERRORS
from ._checks import PARAM_RULES, add_entry, check_name, check_positive
from ._checks import SHAPE_WORDS as _SHAPE_WORDS
from ._checks import probe_states as _test_states
from ._codegen import BlockCode, block_functions
from ._errors import DesignHintWarning, SimulationError
from ._names import param_keys, reference_names, state_names
from .bounds import UncertaintyBounds
from .design import (
    as_gain,
    check_symmetric_positive_definite,
    closed_loop_matrix,
    companion,
    gain_and_P,
    riccati_admissible,
    sliding_surface_roots,
    square_matrix,
)

__all__ = ["TrackingController", "hinf_controller", "adaptive_controller", "TrackingLaw",
           "register_law", "unregister_law", "tracking_laws", "Smoothing"]


def _b_not_positive(t, X, b):
    raise SimulationError(
        f"b(X) = {b!r} <= 0 at t = {t:.6g} s, X = {np.array2string(X)}: the control "
        "law (7) divides by b(X), which Assumption 1 requires positive")


def _tracking_constants(evaluate, BtP: np.ndarray, K: np.ndarray, keys: tuple,
                        law: TrackingLaw, law_keys: dict, params: dict) -> dict:
    """The constants of a :class:`TrackingController` (its ``setup``); ``keys``:
    the parameter keys of delta1, sigma1, delta2, sigma2 and the floor;
    ``law_keys``: those of the law's own parameters, by name."""
    kd1, ks1, kd2, ks2, kfl = keys
    consts = {"k_eval": evaluate, "k_fail": _b_not_positive,
              "k_d1": params[kd1], "k_ns1": -params[ks1],
              "k_d2": params[kd2], "k_ns2": -params[ks2], "k_fl": params[kfl]}
    for i in range(K.shape[0]):
        consts[f"k_p{i}"] = float(BtP[i])
        consts[f"k_K{i}"] = float(K[i])
    if law.constants is not None:
        consts.update(law.constants({p: params[k] for p, k in law_keys.items()}))
    return consts


@dataclass(frozen=True, eq=False)
class TrackingLaw:
    """A control law of the form (7), an entry of the registry of laws.

    The law is ``u = -1/b(X) [M^2 s / (|M s| + eps1(t)) + u_a + u_r]`` with
    ``u_a`` of (9) on the regressor ``phi`` (or ``[phi; 1]``); the entry
    gives what distinguishes one law from another: its robust term ``u_r``,
    its regressor, its own parameters.  Register it with
    :func:`register_law`; :class:`TrackingController` then builds a block of
    it by its ``kind``.

    Parameters
    ----------
    kind : str
        The law's name, which every block built with it carries as
        ``kind`` (:func:`adaptive_hinf.certificates.check` finds the
        block's certificate by it).
    theorem : int or None, optional
        The paper's theorem the law is (1 or 2), kept as the blocks'
        ``theorem``; default None (a law of no theorem of the paper).
    parameters : tuple of str, optional
        The law's own parameters beyond ``delta1``, ``sigma1``, ``delta2``,
        ``sigma2`` and ``smoothing_floor`` (``('r',)`` for Theorem 1); each
        becomes the block's python-control parameter ``'<name>.<parameter>'``.
        Default none.
    augmented : bool, optional
        Whether ``u_a`` uses the augmented regressor ``[phi; 1]`` (Theorem
        2), its squared norm ``||phi||^2 + 1``; default False.
    robust_term : str, optional
        The expression of ``u_r`` in the template language of the blocks:
        Python arithmetic of ``_s`` (``B^T P E``), ``_M``, ``_b``, ``_pp``
        (the regressor's squared norm), ``_e0, _e1, ...`` (the error), ``t``
        and the constants ``k_<name>`` that ``constants`` makes; ``'_s *
        k_ur'`` for Theorem 1.  Default ``''``: ``u_r = 0``.
    constants : callable, optional
        ``constants(values) -> dict`` of the constants ``k_<name>`` that
        ``robust_term`` reads, from the values of the law's ``parameters``
        (a dict by parameter name); default None (no constants).
    descriptions : dict, optional
        ``{'k_<name>': what it is}`` for the exported code; default none.

    See Also
    --------
    adaptive_hinf.controllers.register_law : Registers a law.
    adaptive_hinf.TrackingController : The block of a law.
    adaptive_hinf.certificates.register : Registers the certificate of a kind.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> law = ah.controllers.tracking_laws()["hinf"]
    >>> law.theorem, law.parameters, law.robust_term
    (1, ('r',), '_s * k_ur')
    """

    kind: str
    theorem: int | None = None
    parameters: tuple[str, ...] = ()
    augmented: bool = False
    robust_term: str = ""
    constants: Callable[[dict], dict] | None = None
    descriptions: Mapping[str, str] = field(default_factory=dict)


def _hinf_constants(values: dict) -> dict:
    """``k_ur = 1/(2 r)``, the constant of the robust term (8)."""
    return {"k_ur": 1.0 / (2.0 * values["r"])}


_LAWS: dict[str, TrackingLaw] = {}


def register_law(law: TrackingLaw, *, replace: bool = False) -> TrackingLaw:
    """Register a control law of the form (7) under its ``kind``.

    A law equal to the one registered under its kind (every field ``==``)
    leaves that one there, so that running a definition twice registers it
    once; a different law of a kind already registered is refused unless
    ``replace``.

    Parameters
    ----------
    law : TrackingLaw
        The law; its ``kind`` is the key.
    replace : bool, optional
        Replace a different law registered under that kind; default False.

    Returns
    -------
    TrackingLaw
        The law registered under its kind: ``law``, or the equal one
        registered already.

    Raises
    ------
    ValueError
        For a ``law`` that is not a :class:`TrackingLaw`, a ``kind`` that is
        not a name, or a kind already registered with a different law
        (without ``replace``).

    See Also
    --------
    adaptive_hinf.controllers.unregister_law : Removes it again.
    adaptive_hinf.controllers.tracking_laws : The registered laws.
    adaptive_hinf.certificates.register : The certificate of a kind.

    Examples
    --------
    A law with the robust term ``u_r = kr s``:

    >>> import adaptive_hinf as ah
    >>> def gain(values):
    ...     return {"k_kr": float(values["kr"])}
    >>> ah.controllers.register_law(ah.controllers.TrackingLaw(
    ...     "proportional_robust", parameters=("kr",), robust_term="_s * k_kr",
    ...     constants=gain))                                    # doctest: +ELLIPSIS
    TrackingLaw(kind='proportional_robust', ...)
    >>> ctrl = ah.TrackingController("proportional_robust", ah.cart_pendulum_bounds(),
    ...                              [2, 2], [[20, 2], [2, 6]], None,
    ...                              (0.5, 0.1, 0.5, 0.1), 1e-3, name="controller",
    ...                              parameters={"kr": 5.0})
    >>> ctrl.kind, ctrl.theorem, ctrl.params["controller.kr"]
    ('proportional_robust', None, 5.0)
    >>> ah.controllers.unregister_law("proportional_robust").kind
    'proportional_robust'
    """
    if not isinstance(law, TrackingLaw):
        raise ValueError(f"law must be a TrackingLaw, got {type(law).__name__}")
    if not isinstance(law.kind, str) or not law.kind.isidentifier():
        raise ValueError(f"the law's kind must be a name (letters, digits, _), "
                         f"got {law.kind!r}")
    return add_entry(_LAWS, law.kind, law, "law of kind", replace)


def unregister_law(kind: str) -> TrackingLaw:
    """Remove the law of ``kind`` from the registry.

    Parameters
    ----------
    kind : str
        A registered law's kind.

    Returns
    -------
    TrackingLaw
        The law removed.

    Raises
    ------
    ValueError
        For a kind not registered (the message lists the registered ones).

    See Also
    --------
    adaptive_hinf.controllers.register_law : Registers a law.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.controllers.unregister_law("no_such_law")
    Traceback (most recent call last):
    ...
    ValueError: no law of kind 'no_such_law' is registered (registered: 'hinf', 'adaptive')
    """
    return _LAWS.pop(_law_key(kind))


def tracking_laws() -> dict[str, TrackingLaw]:
    """The registered control laws, by kind (a copy).

    Returns
    -------
    dict
        ``kind -> TrackingLaw``, ``'hinf'`` (Theorem 1) and ``'adaptive'``
        (Theorem 2) first.

    See Also
    --------
    adaptive_hinf.controllers.register_law : Registers another.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> {k: law.theorem for k, law in ah.controllers.tracking_laws().items()}
    {'hinf': 1, 'adaptive': 2}
    """
    return dict(_LAWS)


def _law_key(kind) -> str:
    if not isinstance(kind, str) or kind not in _LAWS:
        known = ", ".join(repr(k) for k in _LAWS)
        raise ValueError(f"no law of kind {kind!r} is registered (registered: {known})")
    return kind


def _law(theorem) -> TrackingLaw:
    """The law of ``TrackingController``'s first argument: a theorem (1 or
    2), a registered kind or a :class:`TrackingLaw`."""
    if isinstance(theorem, TrackingLaw):
        return theorem
    if isinstance(theorem, str):
        return _LAWS[_law_key(theorem)]
    if not isinstance(theorem, bool):
        for law in _LAWS.values():
            if law.theorem is not None and law.theorem == theorem:
                return law
    raise ValueError(f"theorem must be 1 or 2 (or a registered law's kind), got {theorem!r}")


register_law(TrackingLaw("hinf", theorem=1, parameters=("r",), robust_term="_s * k_ur",
                         constants=_hinf_constants, descriptions={"k_ur": "1 / (2 r)"}))
register_law(TrackingLaw("adaptive", theorem=2, augmented=True))


class TrackingController(ct.NonlinearIOSystem):
    """A controller block of Theorem 1 or 2, or of another registered law.

    Made by :func:`hinf_controller` or :func:`adaptive_controller`, which
    check their arguments; the constructor itself checks only ``theorem``,
    ``name``, the shapes of K and P and that the law has its parameters
    (Theorem 1 an r).  The law comes from the registry of laws
    (:func:`~adaptive_hinf.controllers.register_law`).  It warns
    (:class:`~adaptive_hinf.DesignHintWarning`) when a root of the sliding
    surface ``B^T P E = 0`` does not decay.

    Parameters
    ----------
    theorem : {1, 2} or str or TrackingLaw
        Theorem 1 (H-infinity law, with ``u_r = s/(2r)``) or 2 (adaptive law
        with the augmented regressor ``[phi; 1]``, no ``u_r``); or the kind
        of a registered law (``'hinf'``, ``'adaptive'``, or one registered
        with :func:`~adaptive_hinf.controllers.register_law`), or a law.
    bounds : UncertaintyBounds
        ``L``, ``phi`` and ``b`` of Assumptions 1-2 (their ``evaluate`` is
        called at each evaluation of the law).
    K : array_like
        Gain vector, shape (n,).
    P : array_like
        n x n matrix; ``B^T P`` is its last row.
    r : float or None
        H-infinity gain of (8), > 0, for Theorem 1; None for Theorem 2.
    smoothing : sequence of four floats
        ``(delta1, sigma1, delta2, sigma2)``; sigma_i in 1/s.
    floor : float
        The smoothing floor in [0, 1]: the terms are
        ``delta_i max(e^{-sigma_i t}, floor)``.
    name : str
        Block name (keyword only); the parameters are keyed ``'<name>.delta1'``
        etc.
    parameters : dict, optional
        Values of the law's own parameters by name (keyword only), for a law
        with parameters other than r; default none (Theorem 1 takes r from
        ``r``).

    Attributes
    ----------
    theorem : int or None
        1 or 2; None for a law of no theorem.
    kind : str
        The law's kind: ``'hinf'`` (Theorem 1), ``'adaptive'`` (Theorem 2),
        or that of a registered law; what
        :func:`adaptive_hinf.certificates.check` finds the certificate by.
    law : TrackingLaw
        The law's entry in the registry.
    tracking_controller : bool
        True: :func:`adaptive_hinf.closed_loop` takes the block as a controller.
    bounds : UncertaintyBounds
        ``L``, ``phi`` and ``b``.
    K : numpy.ndarray
        Gain vector, shape (n,).
    P : numpy.ndarray
        The matrix P, n x n (as given: ``B^T P`` is its last row).
    order : int
        n.
    rho : float or None
        The attenuation level given to :func:`hinf_controller` (None when not
        given, and for Theorem 2).
    Q : numpy.ndarray or None
        The weighting matrix given to :func:`hinf_controller` (None when not
        given, and for Theorem 2).

    Raises
    ------
    ValueError
        For a ``theorem`` other than 1 or 2 or a registered law's kind, a bad
        ``name``, a K that is not a finite vector, a P that is not a finite
        n x n matrix, Theorem 1 without r, or a law without a value of one of
        its parameters (or with one it does not have).

    See Also
    --------
    adaptive_hinf.hinf_controller : the controller of Theorem 1, checked.
    adaptive_hinf.adaptive_controller : the controller of Theorem 2, checked.
    adaptive_hinf.closed_loop : wires it into a tracking loop.
    adaptive_hinf.controllers.TrackingLaw : the law of a kind.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2],
    ...                           P=[[20, 2], [2, 6]], r=0.09)
    >>> isinstance(ctrl, ah.TrackingController), ctrl.theorem, ctrl.kind, ctrl.order
    (True, 1, 'hinf', 2)
    >>> sorted(ctrl.params)  # doctest: +NORMALIZE_WHITESPACE
    ['controller.delta1', 'controller.delta2', 'controller.r', 'controller.sigma1',
     'controller.sigma2', 'controller.smoothing_floor']
    >>> [round(v, 4) for v in ctrl.smoothing(10.0)]     # 0.5 e^(-0.1 t) at t = 10 s
    [0.1839, 0.1839]
    """

    rho: float | None = None
    Q: np.ndarray | None = None
    tracking_controller = True

    def __init__(self, theorem: int | str | TrackingLaw, bounds: UncertaintyBounds,
                 K: ArrayLike, P: ArrayLike, r: float | None, smoothing: Sequence[float],
                 floor: float, *, name: str, parameters: Mapping[str, float] | None = None
                 ) -> None:
        law = _law(theorem)
        name = check_name(name)
        K = as_gain(K)
        P = square_matrix(P, K.shape[0], "P")
        n = K.shape[0]
        self.law = law
        self.kind = law.kind
        self.theorem = law.theorem
        self.bounds = bounds
        self.K = K
        self.P = P
        self.order = n
        _warn_nondecaying_root(P, name)
        keys = param_keys(name, ["delta1", "sigma1", "delta2", "sigma2", "smoothing_floor",
                                 *law.parameters])
        kd1, ks1, kd2, ks2 = (keys[k] for k in ("delta1", "sigma1", "delta2", "sigma2"))
        kfl = keys["smoothing_floor"]
        self._keys = keys
        params = dict(zip((kd1, ks1, kd2, ks2), smoothing, strict=True))
        params[kfl] = floor
        values = dict(parameters or {})
        if r is not None and "r" in law.parameters:
            values.setdefault("r", r)
        unknown = sorted(set(values) - set(law.parameters))
        if unknown:
            raise ValueError(f"parameters {unknown} are not parameters of the law "
                             f"{law.kind!r} (its parameters: {list(law.parameters)})")
        for p in law.parameters:
            if values.get(p) is None:
                of = f"Theorem {law.theorem}" if law.theorem else f"the law {law.kind!r}"
                raise ValueError(f"a controller of {of} needs {p}, got None")
            params[keys[p]] = values[p]
        law_keys = {p: keys[p] for p in law.parameters}
        BtP = P[-1, :]
        setup = functools.partial(_tracking_constants, bounds.evaluate, BtP, K,
                                  (kd1, ks1, kd2, ks2, kfl), law, law_keys)
        rt = f" + {law.robust_term}" if law.robust_term else ""

        # u0..u{n-1}: X;  u{n}..u{2n}: yr, ..., yr^(n);  u{2n+1}: alpha_hat.
        output = "\n".join(
            [f"_e{i} = u{i} - u{n + i}" for i in range(n)]
            + ["_L, _pp, _b = k_eval(_X)",
               "_s = " + " + ".join(f"k_p{i} * _e{i}" for i in range(n)),
               f"_M = _L - u{2 * n} + (" + " + ".join(f"k_K{i} * _e{i}" for i in range(n))
               + ")",
               "_Ms = _M * _s",
               # smoothing delta_i max(e^{-sigma_i t}, floor); the fractions
               # tend to 0 as s -> 0, also when the smoothing has vanished
               "_g1 = exp(k_ns1 * t)",
               "_g2 = exp(k_ns2 * t)",
               "_um = _M * _Ms / (fabs(_Ms) + k_d1 * (_g1 if _g1 > k_fl else k_fl)) "
               "if _Ms != 0.0 else 0.0",
               "_pp = _pp + 1.0" if law.augmented else "",
               "_w = sqrt(_pp) * fabs(_s)",
               f"_a = u{2 * n + 1}",
               "_ua = _a * _a * _pp * _s / (_w * _a + k_d2 * (_g2 if _g2 > k_fl else k_fl)) "
               "if _s != 0.0 else 0.0",
               "if not _b > 0:",
               "    k_fail(t, _X, _b)",
               f"y0 = -(_um + _ua{rt}) / _b",
               "y1 = _s",
               "y2 = _w"])
        described = {
            **{f"k_p{i}": f"(B^T P)_{i}: s = sum_i (B^T P)_i e_i" for i in range(n)},
            **{f"k_K{i}": f"K_{i} (gain of the error e_{i})" for i in range(n)},
            "k_d1": "delta1", "k_ns1": "-sigma1 [1/s]", "k_d2": "delta2",
            "k_ns2": "-sigma2 [1/s]",
            "k_fl": "smoothing floor: delta_i max(exp(-sigma_i t), floor)",
            **law.descriptions}
        self._code = BlockCode(2 * n + 2, 3, 0, setup, output, feedthrough=True,
                               vectors={"_X": (0, n)}, stops=("k_fail",),
                               descriptions=described)
        outfcn = block_functions(self._code, name)[1]

        super().__init__(None, outfcn,
                         inputs=state_names(n) + reference_names(n) + ["alpha_hat"],
                         outputs=["u", "s", "phi_s_norm"],
                         name=name, params=params)

    def smoothing(self, t: float, params: dict | None = None) -> tuple[float, float]:
        """The smoothing terms ``delta_i max(e^{-sigma_i t}, floor)``, i = 1, 2, at t.

        Parameters
        ----------
        t : float
            Time (s).
        params : dict, optional
            python-control parameter values (``'<name>.delta1'``, ...,
            ``'<name>.smoothing_floor'``) overriding the block's own, as in a
            simulation's ``params``; default None: the block's own.

        Returns
        -------
        tuple of float
            ``(delta1 max(e^{-sigma1 t}, floor), delta2 max(e^{-sigma2 t},
            floor))``, the smoothing of the terms of (7) at t.

        See Also
        --------
        TrackingController.diagnose : Says when these have nearly vanished.
        adaptive_hinf.hinf_controller : Sets delta_i, sigma_i and the floor.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2],
        ...                           P=[[20, 2], [2, 6]], r=0.09)
        >>> ctrl.smoothing(0.0)
        (0.5, 0.5)
        >>> d1, d2 = ctrl.smoothing(10.0, {"controller.delta1": 1.0})   # e^(-0.1 t)
        >>> round(d1, 4), round(d2, 4)
        (0.3679, 0.1839)
        """
        p = dict(self.params, **(params or {}))
        k = self._keys
        fl = p[k["smoothing_floor"]]
        return tuple(p[k[f"delta{i}"]] * max(math.exp(-p[k[f"sigma{i}"]] * t), fl)
                     for i in (1, 2))

    def diagnose(self, t: float, params: dict | None = None) -> str | None:
        """Why a solver may have stopped at t, if this block can tell.

        The simulations add what it says to the message of the
        :class:`~adaptive_hinf.SimulationError` of a solver that stopped or
        used up its budget at t.

        Parameters
        ----------
        t : float
            The time the solver stopped at (s).
        params : dict, optional
            python-control parameter values overriding the block's own, as in
            :meth:`TrackingController.smoothing`; default None: the block's
            own.

        Returns
        -------
        str or None
            The cause and its remedy when the smoothing terms have fallen
            below a thousandth of delta1 or delta2 (the law (7) then nearly
            discontinuous); None otherwise.

        See Also
        --------
        TrackingController.smoothing : The smoothing terms at t.
        adaptive_hinf.simulate : The simulation whose errors it explains.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2],
        ...                           P=[[20, 2], [2, 6]], r=0.09)
        >>> ctrl.diagnose(100.0) is None      # kept above the floor
        True
        >>> ctrl.diagnose(100.0, {"controller.smoothing_floor": 0.0}).split(" (")[0]
        'the smoothing terms of controller have nearly vanished'
        """
        p = dict(self.params, **(params or {}))
        d1, d2 = self.smoothing(t, p)
        if min(d1 / p[self._keys["delta1"]], d2 / p[self._keys["delta2"]]) < 1e-3:
            return (f"the smoothing terms of {self.name} have nearly vanished "
                    f"(delta1 e^(-sigma1 t) = {d1:.3g}, delta2 e^(-sigma2 t) = {d2:.3g} at "
                    f"t = {t:.6g} s), so the control law (7) is close to a discontinuous "
                    "one that the solver cannot step across; remedy: keep the smoothing "
                    "above a floor (smoothing_floor > 0, the default, or strict=False), "
                    "or a shorter horizon")
        return None


DEFAULT_SMOOTHING_FLOOR = 1e-3


@dataclass(frozen=True)
class Smoothing:
    """The smoothing terms of the robust control laws, checked once.

    Theorems 1 and 2 smooth the robust terms of (9) and (19) with
    ``delta_i e^{-sigma_i t}``; the toolbox holds ``e^{-sigma_i t}`` above a
    floor, so the terms are ``delta_i max(e^{-sigma_i t}, smoothing_floor)``
    unless ``strict``.  The controllers, the paper's scenarios and the
    gallery's tasks take their smoothing keywords through this record, so a
    value is checked by one rule (the rule of the block parameter of the same
    name) wherever it is given.  Each field is kept as the attribute of the
    same name.

    Parameters
    ----------
    delta1, sigma1, delta2, sigma2 : float, optional
        The amplitudes ``delta_i``, > 0 (default 0.5), and decay rates
        ``sigma_i`` (1/s), >= 0 (default 0.1), of the smoothing terms.
    smoothing_floor : float, optional
        Floor in [0, 1] under ``e^{-sigma_i t}``; default 1e-3 (see
        :func:`adaptive_hinf.hinf_controller`).
    strict : bool, optional
        The paper's law exactly: no floor (:attr:`floor` is 0); default False.

    Raises
    ------
    ValueError
        Naming the field: a ``delta_i`` not > 0, a ``sigma_i`` not >= 0, a
        ``smoothing_floor`` outside [0, 1], a ``strict`` that is not a bool.

    See Also
    --------
    adaptive_hinf.hinf_controller : the controller of Theorem 1.
    adaptive_hinf.adaptive_controller : the controller of Theorem 2.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> sm = ah.Smoothing(delta1=2.0, delta2=2.0)
    >>> sm.terms, sm.floor
    ((2.0, 0.1, 2.0, 0.1), 0.001)
    >>> ah.Smoothing(strict=True).floor
    0.0
    >>> ah.Smoothing(sigma1=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: sigma1 must be finite and >= 0, got -1.0
    """

    delta1: float = 0.5
    sigma1: float = 0.1
    delta2: float = 0.5
    sigma2: float = 0.1
    smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR
    strict: bool = False

    def __post_init__(self) -> None:
        for name in ("delta1", "sigma1", "delta2", "sigma2", "smoothing_floor"):
            object.__setattr__(self, name, PARAM_RULES[name](getattr(self, name), name))
        if not isinstance(self.strict, (bool, np.bool_)):
            raise ValueError(f"strict must be True or False, got {self.strict!r}")
        object.__setattr__(self, "strict", bool(self.strict))

    @property
    def terms(self) -> tuple[float, float, float, float]:
        """``(delta1, sigma1, delta2, sigma2)``, the order of the block's parameters.

        See Also
        --------
        Smoothing.floor : the floor the law uses.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ah.Smoothing(delta2=0.3).terms
        (0.5, 0.1, 0.3, 0.1)
        """
        return (self.delta1, self.sigma1, self.delta2, self.sigma2)

    @property
    def floor(self) -> float:
        """The floor the law uses: ``smoothing_floor``, or 0 when ``strict``.

        See Also
        --------
        Smoothing.terms : the smoothing terms.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ah.Smoothing(smoothing_floor=0.01).floor, ah.Smoothing(strict=True).floor
        (0.01, 0.0)
        """
        return 0.0 if self.strict else self.smoothing_floor

    def design_entries(self) -> dict:
        """The entries a scenario's ``design`` holds for the smoothing.

        Returns
        -------
        dict
            ``'delta'`` ``(delta1, delta2)``, ``'sigma'`` ``(sigma1, sigma2)``,
            ``'smoothing_floor'`` and ``'strict'``.

        See Also
        --------
        adaptive_hinf.scenario.Scenario : whose ``design`` holds them.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> ah.Smoothing(delta1=2.0, delta2=2.0).design_entries()["delta"]
        (2.0, 2.0)
        """
        return {"delta": (self.delta1, self.delta2), "sigma": (self.sigma1, self.sigma2),
                "smoothing_floor": self.smoothing_floor, "strict": self.strict}


def _smoothing(smoothing, *values) -> tuple | Smoothing:
    """The controllers' smoothing: the record ``smoothing`` (the six keywords
    then left at their defaults), or the keywords' values (made a record in
    :func:`_prepare`, in the order the arguments are checked)."""
    if smoothing is None:
        return values
    if not isinstance(smoothing, Smoothing):
        raise ValueError(f"smoothing must be a Smoothing, got {type(smoothing).__name__}")
    given = [f.name for f, v in zip(fields(Smoothing), values, strict=True) if v != f.default]
    if given:
        raise ValueError("give the smoothing either as smoothing= or as its keywords, not "
                         f"both (also given: {', '.join(given)})")
    return smoothing


# The errors a bound may raise at one particular state without being wrong, and
# the states it is tried at, are _checks' (the plants are probed the same way).
def _is_real_scalar(v) -> bool:
    return np.ndim(v) == 0 and np.asarray(v).dtype.kind in "iuf"


def _describe(v) -> str:
    a = np.asarray(v)
    if a.dtype.kind in "iuf" and a.ndim > 0:
        return f"an array of shape {a.shape}"
    return f"{type(v).__name__} {v!r}"[:80]


def _check_bound_value(fname: str, v, p: int, X: np.ndarray, of_x: str) -> None:
    """The result ``v`` of ``bounds.<fname>(X)``: real scalars for L and b, a
    vector of p values for phi, three real scalars for evaluate (the second,
    a squared norm, >= 0)."""
    if fname in ("L", "b") and not _is_real_scalar(v):
        raise ValueError(f"bounds.{fname}(X) must return a real scalar (a float) "
                         f"{of_x}, got {_describe(v)}")
    if fname == "phi":
        ph = np.asarray(v)
        if ph.dtype.kind not in "iuf" or ph.ndim > 1:
            raise ValueError(f"bounds.phi(X) must return a vector of n_params = {p} "
                             f"real values {of_x}, got {_describe(v)}")
        if ph.size != p:
            raise ValueError(
                f"phi(X) has {ph.size} entr{'y' if ph.size == 1 else 'ies'} but "
                f"n_params = {p}: bounds.phi(X) is the regressor of the n_params "
                "unknown parameters theta(t), one entry per parameter; give "
                "UncertaintyBounds the n_params of its phi")
    if fname == "evaluate":
        try:
            ok = len(v) == 3 and all(_is_real_scalar(x) for x in v)
        except TypeError:
            ok = False
        if not ok:
            raise ValueError("bounds.evaluate(X) must return three real scalars "
                             f"(L(X), ||phi(X)||^2, b(X)) {of_x}, got {_describe(v)}")
        if float(v[1]) < 0:
            raise ValueError(f"bounds.evaluate(X) returns ||phi(X)||^2 = {v[1]!r} < 0 "
                             f"at X = {X.tolist()}: its second value is a squared norm")


def _probe_bounds(bounds: UncertaintyBounds, n: int) -> None:
    """Call ``bounds.L``, ``phi``, ``b`` and ``evaluate`` at test states of
    length n and refuse a mistake of signature: an exception that is not a
    domain error, a result of the wrong kind or length, an ``evaluate`` that
    disagrees with the three.  Where a function fails with a domain error at
    every test state it is left untried."""
    p = int(bounds.n_params)
    of_x = f"(X the state vector of length n = {n}, one entry per gain in K)"
    names = ("L", "phi", "b", "evaluate")
    checked: set[str] = set()
    for X in _test_states(n):
        vals = {}
        for fname in names:
            fn = getattr(bounds, fname)
            try:
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    vals[fname] = fn(X.copy())
            except _DOMAIN_ERRORS as exc:
                if not (isinstance(exc, ValueError) and not isinstance(exc, SimulationError)
                        and any(w in str(exc) for w in _SHAPE_WORDS)):
                    continue     # a domain error at this state: try the next one
                raise ValueError(
                    f"bounds.{fname}(X) raised {type(exc).__name__}: {exc} at "
                    f"X = {X.tolist()} {of_x}; the bounds must be functions of the plant's "
                    f"state alone, for a plant of order {n}") from exc
            except Exception as exc:   # noqa: BLE001 - any other error is a mistake
                raise ValueError(
                    f"bounds.{fname}(X) raised {type(exc).__name__}: {exc} at "
                    f"X = {X.tolist()} {of_x}; the bounds must be functions of the plant's "
                    f"state alone, for a plant of order {n} (are they written for another "
                    "plant, or for (X, t)?)") from exc
            if fname not in checked:     # checked as soon as it has a value
                checked.add(fname)
                _check_bound_value(fname, vals[fname], p, X, of_x)
        if len(vals) == len(names):
            ph = np.asarray(vals["phi"], dtype=float)
            want = (float(vals["L"]), float(np.dot(ph.ravel(), ph.ravel())), float(vals["b"]))
            got = tuple(float(x) for x in vals["evaluate"])
            if not all(abs(g - w) <= 1e-8 * (1.0 + abs(w)) or not (math.isfinite(g)
                                                                     and math.isfinite(w))
                       for g, w in zip(got, want, strict=True)):
                raise ValueError(
                    f"bounds.evaluate(X) = {got} disagrees with (L(X), ||phi(X)||^2, b(X)) = "
                    f"{want} at X = {X.tolist()}: the controller uses evaluate, the "
                    "certificates and the audit L, phi and b; make them the same bounds")
            return


def _warn_nondecaying_root(P: np.ndarray, name: str) -> None:
    """A :class:`~adaptive_hinf.DesignHintWarning` when a root of the sliding
    surface ``B^T P E = 0`` (P's last row as a polynomial) does not decay: on
    ``s = 0`` the error then does not converge, whatever the robust terms do.

    Only a root with a real part >= 0 is warned of.  A stable but slow root is
    not: measured (``design.design_report`` on the paper's and the gallery's
    loops), the chaotic gyro tracks to 1e-5 of its amplitude with its slowest
    root at 0.27 times the reference's bandwidth, the cart-pendulum's loops to
    1.3-6.3 % at 0.32, the flexible joint with Q = I to 7.3 % at 0.36: no ratio
    separates the loops that work from those that do not, so the report names
    a slow root only where the late error is large."""
    if P.shape[0] < 2 or P[-1, -1] == 0.0 or not np.all(np.isfinite(P[-1])):
        return
    roots = sliding_surface_roots(P)
    worst = roots[int(np.argmax(roots.real))]
    if worst.real >= -1e-9 * (1.0 + abs(worst)):
        root = f"{worst.real:.4g}{worst.imag:+.4g}j" if worst.imag else f"{worst.real:.4g}"
        warnings.warn(f"{name}: the sliding surface B^T P E = 0 has the root {root} 1/s, "
                      "which does not decay: on s = 0 the tracking error does not "
                      "converge; choose P with design.solve_riccati_inequality (and see "
                      "design.design_report)", DesignHintWarning, stacklevel=4)


def _prepare(bounds, K, P, smoothing, validate, name):
    """Check the arguments both controllers share: the name, the bounds (called
    at test states, :func:`_probe_bounds`), K and P of one order (blaming the
    one that is wrong), the smoothing terms; with ``validate``, A Hurwitz and
    P symmetric positive definite.  Returns K, P, the smoothing values and A."""
    check_name(name)
    if not isinstance(bounds, UncertaintyBounds):
        raise ValueError(f"bounds must be an UncertaintyBounds, got {type(bounds).__name__}")
    K, P = gain_and_P(K, P)
    n = K.shape[0]
    smoothing = smoothing if isinstance(smoothing, Smoothing) else Smoothing(*smoothing)
    A = closed_loop_matrix(K)
    if validate:
        eig = np.linalg.eigvals(A)
        if np.max(eig.real) >= 0:
            raise ValueError(f"K = {K} does not make A = Lambda - B K^T Hurwitz "
                             f"(eigenvalues {np.round(eig, 6)})")
        check_symmetric_positive_definite(P, "P")
    _probe_bounds(bounds, n)
    return K, P, smoothing, A


def _check_6(P, A, K, r, rho, Q) -> None:
    """Refuse a P for which (6) cannot hold (``design.riccati_admissible``),
    with the quantity, the eigenvalue and the remedy."""
    _, B = companion(A.shape[0])
    res = riccati_admissible(P, A, B, r, rho=rho, Q=Q)
    if res.holds:
        return
    remedy = ("; design P with ah.design.solve_riccati_inequality(A, B, Q, rho, r) "
              "(A = ah.design.closed_loop_matrix(K)), or pass check=False to build it anyway")
    ev = f"{res.max_eigenvalue:.6g}"
    if rho is not None and Q is not None:
        raise ValueError(f"P fails (6) for rho = {rho:g}, r = {r:g} and the given Q, with "
                         f"K = {K.tolist()}: {res.reason}{remedy}")
    if rho is not None:
        raise ValueError(f"P fails (6) for every Q > 0 with rho = {rho:g}, r = {r:g}: "
                         "A^T P + P A + (1/rho^2 - 1/r) P B B^T P has largest eigenvalue "
                         f"{ev} >= 0 (A = Lambda - B K^T, K = {K.tolist()}){remedy}")
    if Q is not None:
        raise ValueError(f"P fails (6) for every rho with the given Q and r = {r:g}: "
                         f"A^T P + P A + Q - P B B^T P / r has largest eigenvalue {ev} > 0 "
                         f"(A = Lambda - B K^T, K = {K.tolist()}){remedy}")
    raise ValueError(f"P fails (6) for every rho and Q > 0 with r = {r:g}: "
                     f"A^T P + P A - P B B^T P / r has largest eigenvalue {ev} >= 0 "
                     f"(A = Lambda - B K^T, K = {K.tolist()}){remedy}")


def hinf_controller(bounds: UncertaintyBounds, K: ArrayLike, P: ArrayLike, *, r: float,
                    rho: float | None = None, Q: ArrayLike | None = None,
                    delta1: float = 0.5, sigma1: float = 0.1,
                    delta2: float = 0.5, sigma2: float = 0.1,
                    smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR, strict: bool = False,
                    smoothing: Smoothing | None = None,
                    validate: bool = True, check: bool = True, name: str = "controller"
                    ) -> TrackingController:
    """Robust adaptive H-infinity controller of Theorem 1, (7)-(9).

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L(X)``, ``phi(X)`` and ``b(X)`` of Assumptions 1-2.  They are called
        once, at test states of length n (``zeros(n)``, then two nonzero ones
        where a domain error stops them at one), when the block is built.
    K : array_like
        Gain vector (n,) making ``A = Lambda - B K^T`` Hurwitz.
    P : array_like
        Symmetric positive-definite n x n matrix satisfying (6); see
        :func:`adaptive_hinf.design.solve_riccati_inequality` and
        :func:`adaptive_hinf.design.check_riccati_inequality`.
    r : float
        H-infinity controller gain of (8), > 0.
    rho : float, optional
        The attenuation level P was designed for, > 0.  Given, P is checked
        against (6) for it (below) and kept as the attribute ``rho``, where
        :func:`adaptive_hinf.certificates.check` finds it.
    Q : array_like, optional
        The weighting matrix P was designed for, n x n symmetric positive
        definite; checked and kept as ``rho`` is.
    delta1, sigma1, delta2, sigma2 : float, optional
        Smoothing terms ``delta_i e^{-sigma_i t}`` (sigma_i in 1/s);
        ``delta_i > 0``, ``sigma_i >= 0``.  Defaults 0.5 and 0.1 (the
        cart-pendulum values of Sect. 4.1).
    smoothing_floor : float, optional
        Lower bound on ``e^{-sigma_i t}``: the smoothing terms are
        ``delta_i max(e^{-sigma_i t}, smoothing_floor)``.  Default 1e-3, reached
        after ``ln(1000)/sigma_i`` (69 s for ``sigma_i = 0.1``), so the paper's
        horizons are untouched.  A departure from the paper: with the terms
        vanishing the law tends to a discontinuous one that no solver can
        follow for long (a cart-pendulum run stops near t = 110 s); held
        above the floor, the guarantee becomes an ultimately bounded error
        (the bound grows with ``delta_i * smoothing_floor``) instead of
        convergence to zero.
    strict : bool, optional
        The paper's law exactly (``smoothing_floor = 0``); default False.
    smoothing : Smoothing, optional
        The six smoothing values above as one record
        (:class:`~adaptive_hinf.Smoothing`), instead of the keywords (which
        are then left at their defaults).
    validate : bool, optional
        Check that A is Hurwitz and P symmetric positive definite, and (with
        ``check``) that P can satisfy (6) (default).  ``False`` builds the
        block with any K and P (``B^T P`` is P's last row), (6) unchecked.
    check : bool, optional
        Refuse a P for which (6), ``A^T P + P A + Q + (1/rho^2 - 1/r) P B B^T P
        <= 0``, cannot hold (default).  Since ``Q > 0`` and
        ``P B B^T P / rho^2 >= 0``, (6) needs ``A^T P + P A - P B B^T P / r``
        negative definite, and that is also enough for some pair (rho, Q)
        (``Q = mu/2 I``, ``rho^2 >= 2 ||P B||^2 / mu`` where ``-mu`` is its
        largest eigenvalue): without rho and Q, that is the test.  With rho
        alone, ``A^T P + P A + (1/rho^2 - 1/r) P B B^T P < 0`` (some Q > 0
        fits); with Q alone, ``A^T P + P A + Q - P B B^T P / r <= 0`` (needed
        for every rho); with both, (6) itself
        (:func:`adaptive_hinf.design.check_riccati_inequality`).  ``False``
        builds a P that fails (6), for studies.
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    TrackingController
        Inputs ``x[0..n-1]``, ``yr[0..n]``, ``alpha_hat``; outputs ``u``,
        ``s``, ``phi_s_norm``; parameters ``'<name>.delta1'``,
        ``'<name>.sigma1'``, ``'<name>.delta2'``, ``'<name>.sigma2'``,
        ``'<name>.r'``, ``'<name>.smoothing_floor'``; no states (a static
        block); attributes ``theorem = 1``, ``kind = 'hinf'``, ``K``, ``P``, ``rho``,
        ``Q``.

    Raises
    ------
    ValueError
        A bad value (naming it); K and P of different orders (naming both);
        with ``validate``, A not Hurwitz or P not symmetric positive definite;
        with ``validate`` and ``check``, a P that cannot satisfy (6) (the
        message gives the eigenvalue that fails and the remedy); bounds that
        fail at the test state other than by a domain error (a
        ``TypeError``, ``IndexError``: written for another order or
        signature), that return other than real scalars for L and b, a phi of
        other than ``n_params`` entries, or an ``evaluate`` that disagrees
        with them; a ``check`` that is not a bool; a ``smoothing_floor``
        outside [0, 1] (the rules of :class:`~adaptive_hinf.Smoothing`); a
        ``smoothing`` given together with a smoothing keyword.

    See Also
    --------
    adaptive_hinf.adaptive_controller : the controller of Theorem 2.
    adaptive_hinf.design.solve_riccati_inequality : a P satisfying (6).
    adaptive_hinf.adaptation_law : the adaptation law (10) it is wired with.
    adaptive_hinf.closed_loop : wires it into a tracking loop.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> ctrl = ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2],
    ...                           P=[[20, 2], [2, 6]], r=0.09)
    >>> ctrl.input_labels
    ['x[0]', 'x[1]', 'yr[0]', 'yr[1]', 'yr[2]', 'alpha_hat']
    >>> ctrl.output_labels
    ['u', 's', 'phi_s_norm']

    A P that no rho and Q make satisfy (6) is refused:

    >>> ah.hinf_controller(ah.cart_pendulum_bounds(), K=[2, 2], P=np.eye(2), r=1.0)
    Traceback (most recent call last):
    ...
    ValueError: P fails (6) for every rho and Q > 0 with r = 1: ... 0.192582 >= 0 ...
    """
    r = check_positive(r, "r")
    if rho is not None:
        rho = check_positive(rho, "rho")
    if not isinstance(check, (bool, np.bool_)):
        raise ValueError(f"check must be True or False, got {check!r}")
    K, P, sm, A = _prepare(bounds, K, P, _smoothing(
        smoothing, delta1, sigma1, delta2, sigma2, smoothing_floor, strict), validate,
                           name)
    Qm = None
    if Q is not None:
        Qm = check_symmetric_positive_definite(square_matrix(Q, A.shape[0], "Q"), "Q")
    if validate and check:
        _check_6(P, A, K, r, rho, Qm)
    ctrl = TrackingController(1, bounds, K, P, r, sm.terms, sm.floor,
                              name=name)
    ctrl.rho, ctrl.Q = rho, Qm
    return ctrl


def adaptive_controller(bounds: UncertaintyBounds, K: ArrayLike, P: ArrayLike, *,
                        delta1: float = 0.5, sigma1: float = 0.1,
                        delta2: float = 0.5, sigma2: float = 0.1,
                        smoothing_floor: float = DEFAULT_SMOOTHING_FLOOR,
                        strict: bool = False, smoothing: Smoothing | None = None,
                        validate: bool = True, name: str = "controller"
                        ) -> TrackingController:
    """Adaptive controller of Theorem 2: (7) with ``u_r = 0`` and (19).

    The disturbance is absorbed into the augmented parameter
    ``theta_a = [theta; d]`` with regressor ``phi_a(X) = [phi(X); 1]`` (18).

    Parameters
    ----------
    bounds : UncertaintyBounds
        ``L(X)``, ``phi(X)`` and ``b(X)``, called once at test states of length
        n when the block is built (as for :func:`hinf_controller`).
    K : array_like
        Gain vector (n,) making ``A = Lambda - B K^T`` Hurwitz.
    P : array_like
        n x n, the solution of ``A^T P + P A = -W`` with ``W > 0``
        (:func:`adaptive_hinf.design.solve_lyapunov`).
    delta1, sigma1, delta2, sigma2 : float, optional
        Smoothing terms ``delta_i e^{-sigma_i t}`` (sigma_i in 1/s), as for
        :func:`hinf_controller`; ``delta_i > 0``, ``sigma_i >= 0``.  Defaults
        0.5 and 0.1.
    smoothing_floor : float, optional
        Lower bound on ``e^{-sigma_i t}``, in [0, 1], as for
        :func:`hinf_controller`; default 1e-3.
    strict : bool, optional
        The paper's law exactly (``smoothing_floor = 0``); default False.
    smoothing : Smoothing, optional
        The six smoothing values above as one record
        (:class:`~adaptive_hinf.Smoothing`), instead of the keywords (which
        are then left at their defaults).
    validate : bool, optional
        Check that A is Hurwitz and P symmetric positive definite (default);
        ``False`` builds the block with any P (``B^T P`` is P's last row).
    name : str, optional
        Block name, default ``'controller'``.

    Returns
    -------
    TrackingController
        As :func:`hinf_controller`, without the parameter ``r``;
        ``theorem = 2``, ``kind = 'adaptive'``.

    Raises
    ------
    ValueError
        As :func:`hinf_controller`, without (6).

    See Also
    --------
    adaptive_hinf.hinf_controller : the controller of Theorem 1.
    adaptive_hinf.design.solve_lyapunov : the P of ``A^T P + P A = -W``.
    adaptive_hinf.closed_loop : wires it into a tracking loop.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> K = [2, 2, 2]
    >>> P = ah.design.solve_lyapunov(ah.design.closed_loop_matrix(K), np.eye(3))
    >>> ctrl = ah.adaptive_controller(ah.genesio_tesi_bounds(), K, P,
    ...                               delta1=2, delta2=2)
    >>> ctrl.theorem
    2
    """
    K, P, sm, _ = _prepare(bounds, K, P, _smoothing(
        smoothing, delta1, sigma1, delta2, sigma2, smoothing_floor, strict), validate,
                           name)
    return TrackingController(2, bounds, K, P, None, sm.terms, sm.floor,
                              name=name)
