"""The scenario families: their default perturbations and the check of the set
their bounds were designed for (:func:`register_family`)."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping

import numpy as np
from scipy.integrate import solve_ivp

from .._checks import add_entry, remove_entry
from ..config import get_default
from ..paper import cart_masses
from ..plants import CART_PENDULUM
from ._checks import check_names
from ._distributions import Uniform
from ._runs import load_factory

CART = "adaptive_hinf.paper:cart_pendulum_scenario"
GT = "adaptive_hinf.paper:genesio_tesi_scenario"

# the default tables of monte_carlo, by scenario factory (their documentation is
# the package's DEFAULT_PERTURBATIONS, the same dict)
DEFAULT_PERTURBATIONS = {
    CART: {
        "cart_mass_amplitude": Uniform(0.0, 0.25),
        "cart_mass_frequency": Uniform(0.5, 10.0),
        "pole_mass_scale": Uniform(0.5, 2.0),
        "disturbance_amplitude": Uniform(0.0, 5.0),
        "disturbance_frequency": Uniform(1.0, 20.0),
        "initial_state": Uniform([-0.5, -1.0], [0.5, 1.0]),
    },
    GT: {
        "theta_mean": Uniform([-2.0, 0.0, 0.0], [2.0, 4.0, 2.4]),
        "theta_amplitude": Uniform([0.0, 0.0, 0.0], [9.0, 3.0, 1.5]),
        "theta_frequency": Uniform([0.5, 0.5, 0.5], [2.0, 2.0, 2.0]),
        "theta_phase": Uniform([0.0, 0.0, 0.0], [2 * np.pi] * 3),
        "drive_initial_state": Uniform([-1.0, -2.0, 0.0], [1.0, 0.0, 2.0]),
    },
}


# --- the set the bounds were designed for --------------------------------------------

def cart_design_set(kw: dict, T: float, response=None) -> str:
    """Why the masses leave ``m_p(t) <= m_c(t) <= m_max`` on [0, T] (the
    assumption behind ``b(X)``, Sect. 4.1), or '': the cart-pendulum family's
    own check (:data:`adaptive_hinf.plants.CART_PENDULUM`) on the scenario's laws."""
    mc, mp = cart_masses(kw["cart_mass_mean"], kw["cart_mass_amplitude"],
                         kw["cart_mass_frequency"], kw["pole_mass_scale"])
    return CART_PENDULUM.check_design_set({"cart_mass": mc, "pole_mass": mp}, T,
                                          m_max=kw["m_max"],
                                          samples=get_default("simulate.npoints"))


def gt_design_set(kw: dict, T: float, response=None) -> str:
    """Why the drive (28) from the drawn state leaves every bounded set on
    [0, T] (the theorems assume a bounded reference), or ''.  The bounds
    ``L = x1^2, phi = -X`` describe the response exactly for every theta(t).
    A run that succeeded shows its drive (the reference outputs); otherwise
    the drive is integrated alone."""
    if response is not None:
        yr = np.asarray([response.outputs[list(response.output_labels).index(f"yr[{i}]")]
                         for i in range(3)])
        if np.abs(yr[0]).max() <= 1e3:
            return ""

    def rhs(t, x):
        return [x[1], x[2], -6.0 * x[0] - 2.92 * x[1] - 1.2 * x[2] + x[0] * x[0]]

    def escape(t, x):
        return 1e3 - abs(x[0])
    escape.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads it

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sol = solve_ivp(rhs, (0.0, T), kw["drive_initial_state"], method="LSODA",
                        rtol=1e-6, atol=1e-9, events=escape)
    if sol.status == 1 or not sol.success:
        t_esc = sol.t[-1]
        return (f"the drive (28) from x(0) = {list(kw['drive_initial_state'])} diverges "
                f"(|x1| > 1000 at t = {t_esc:.3g} s): the reference is unbounded")
    return ""


DESIGN_SETS = {CART: cart_design_set, GT: gt_design_set}


def register_family(factory: str, perturbations: dict, design_set: Callable | None = None,
                    *, replace: bool = False) -> tuple[dict, Callable | None]:
    """Give a scenario family its default perturbations and design-set check.

    A family registered already with an equal table (``==``) and the same
    check (or ``design_set`` None) is left as it is, so that running a
    definition twice registers it once; a family registered already with a
    different table or check is refused unless ``replace``.

    Parameters
    ----------
    factory : str
        The family's factory as in its scenarios' recipes, ``'module:function'``.
    perturbations : dict
        ``{keyword: distribution}``, the default table of :func:`monte_carlo`;
        every name must be a keyword of the factory.
    design_set : callable, optional
        ``design_set(kwargs, T, response) -> str``: why a run's keyword values
        leave the set the bounds were designed for ('' if they do not); called
        in the worker with the factory's keyword values, the horizon and the
        response (None when the run failed).  A module-level function, so that
        it pickles.  Default: keep the family's check, if it has one.
    replace : bool, optional
        Replace the table and the check of a family registered already with
        different ones; default False.

    Returns
    -------
    tuple
        ``(perturbations, design_set)``, the family's entry as registered: its
        table and its check (None if it has none).

    Raises
    ------
    ValueError
        If ``factory`` is not ``'module:function'`` naming an importable
        callable, ``perturbations`` is not a dict of its keywords,
        ``design_set`` is not callable, or the family is registered already
        with a different table or check (without ``replace``).

    See Also
    --------
    adaptive_hinf.sweep.unregister_family : removes a family's entry.
    adaptive_hinf.sweep.monte_carlo : uses the registered table by default.
    adaptive_hinf.sweep.DEFAULT_PERTURBATIONS : the tables, by factory.
    adaptive_hinf.register_family : registers a plant family (not a scenario family).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> cart = "adaptive_hinf.paper:cart_pendulum_scenario"
    >>> saved = ah.sweep.DEFAULT_PERTURBATIONS[cart]
    >>> table, check = ah.sweep.register_family(
    ...     cart, {"initial_state": ah.sweep.Uniform([-1, -1], [1, 1])}, replace=True)
    >>> ah.sweep.monte_carlo("cart_pendulum_case1_rho1", 1, seed=0, T=0.5,
    ...                      progress=False).parameters
    ('initial_state',)
    >>> table, check = ah.sweep.register_family(cart, saved, replace=True)   # the defaults
    """
    if not isinstance(factory, str) or ":" not in factory:
        raise ValueError(f"factory must be 'module:function', got {factory!r}")
    try:
        fn = load_factory(factory)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ValueError(f"factory {factory!r} cannot be imported: {exc}") from None
    if not callable(fn):
        raise ValueError(f"factory {factory!r} is not callable")
    if not isinstance(perturbations, Mapping):
        raise ValueError(f"perturbations must be a dict {{keyword: distribution}}, got "
                         f"{type(perturbations).__name__}")
    check_names(list(perturbations), factory, "perturbations")
    if design_set is not None and not callable(design_set):
        raise ValueError(f"design_set must be a function (kwargs, T, response) -> str, got "
                         f"{design_set!r}")
    # the entry is the pair (table, check); design_set=None keeps the check registered
    entries = {name: (table, DESIGN_SETS.get(name))
               for name, table in DEFAULT_PERTURBATIONS.items()}
    entry = (dict(perturbations),
             design_set if design_set is not None else DESIGN_SETS.get(factory))
    table, check = add_entry(entries, factory, entry, "sweep family", replace)
    DEFAULT_PERTURBATIONS[factory] = table
    if check is not None:
        DESIGN_SETS[factory] = check
    return table, check


def unregister_family(factory: str) -> tuple[dict, Callable | None]:
    """Remove a scenario family's default perturbations and design-set check.

    Parameters
    ----------
    factory : str
        A registered family's factory, ``'module:function'``.

    Returns
    -------
    tuple
        ``(perturbations, design_set)``, the entry removed: the family's
        table and its check (None if it had none); pass them to
        :func:`register_family` to restore it.

    Raises
    ------
    ValueError
        If no family of that factory is registered (the message lists those
        that are).

    See Also
    --------
    adaptive_hinf.sweep.register_family : registers a family.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> ah.sweep.unregister_family("mymodule:my_scenario")   # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: no sweep family 'mymodule:my_scenario' is registered (registered: ...
    """
    return remove_entry(DEFAULT_PERTURBATIONS, factory, "sweep family"), DESIGN_SETS.pop(
        factory, None)
