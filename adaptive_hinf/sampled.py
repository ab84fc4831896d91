"""Sampled-data implementation: controller and adaptation law at a sample period.

On a real controller the law (7) and the adaptation law run at a sample
period ``dt``: the state is sampled, ``u`` is computed and held constant (a
zero-order hold) until the next sample, and ``alpha_hat`` is updated once per
period.  python-control interconnects blocks of one time base only, so the
continuous part of the loop (plant, reference, disturbance) is sampled too:
:func:`~adaptive_hinf.sampled_plant` integrates it over each period with ``u`` held (fixed-step
Runge-Kutta, ``substeps`` per period), which is exact up to the integration
error because nothing in it switches within a period.
"""

from __future__ import annotations

import functools
import math

import control as ct
import numpy as np

from ._codegen import BlockCode, make_block
from ._fused import fuse
from ._naming import SimulationError, check_positive
from .controllers import TrackingController

__all__ = ["sampled_closed_loop", "sampled_controller", "sampled_adaptation_law",
           "sampled_plant"]


def _check_dt(dt) -> float:
    return check_positive(dt, "dt (sample period)")


def sampled_controller(controller: TrackingController, dt: float) -> ct.NonlinearIOSystem:
    """The controller block as a discrete-time block of period ``dt``.

    Same law, signals, name and parameters as ``controller``; evaluated at the
    sample times only (its output is held in between by the loop).

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> c = ah.paper.cart_pendulum_scenario(1, 0.3).blocks["controller"]
    >>> ah.sampled_controller(c, 1e-3).dt
    0.001
    """
    if not isinstance(controller, TrackingController):
        raise ValueError("controller must come from hinf_controller or adaptive_controller")
    dt = _check_dt(dt)
    sys = ct.nlsys(None, controller.outfcn, inputs=controller.input_labels,
                   outputs=controller.output_labels, params=dict(controller.params),
                   dt=dt, name=controller.name)
    sys._code = controller._code      # a static law: the same template
    return sys


def _sampled_adaptation_constants(kg: str, kl: str, km: str, dt: float, params: dict) -> dict:
    """The constants of :func:`sampled_adaptation_law` (its ``setup``)."""
    g, lk = params[kg], params[kl]
    if lk > 0:
        decay = math.exp(-g * lk * dt)
        a, b = decay, (1.0 - decay) / lk
    else:
        a, b = 1.0, g * dt
    return {"k_a": a, "k_b": b, "k_amax": params[km]}


def sampled_adaptation_law(adaptation: ct.NonlinearIOSystem, dt: float
                           ) -> ct.NonlinearIOSystem:
    """An adaptation law (from :func:`adaptation_law`) as a discrete-time block.

    With its input held over a period (zero-order hold) the law is integrated
    exactly: ``alpha_hat[k+1] = alpha_hat[k] + gamma dt w[k]`` without leakage,
    ``alpha_hat[k+1] = a alpha_hat[k] + (1 - a) w[k] / leakage`` with
    ``a = exp(-gamma leakage dt)`` with it; then the projection, if any, stops
    it at ``alpha_max``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> law = ah.sampled_adaptation_law(ah.adaptation_law(0.5), 0.01)
    >>> law.dynamics(0.0, [1.0], [2.0])   # 1 + 0.5 * 0.01 * 2
    array([1.01])
    """
    dt = _check_dt(dt)
    if not isinstance(adaptation, ct.NonlinearIOSystem):
        raise ValueError("adaptation must come from adaptive_hinf.adaptation_law, got "
                         f"{type(adaptation).__name__}")
    name = adaptation.name
    try:
        p = adaptation.params
        if not all(f"{name}.{k}" in p for k in ("gamma", "leakage", "alpha_max")):
            raise KeyError
    except (AttributeError, KeyError):
        raise ValueError("adaptation must come from adaptive_hinf.adaptation_law") from None
    kg, kl, km = (f"{name}.{k}" for k in ("gamma", "leakage", "alpha_max"))
    setup = functools.partial(_sampled_adaptation_constants, kg, kl, km, dt)
    code = BlockCode(1, 1, 1, setup, "y0 = x0",
                     "_n = k_a * x0 + k_b * u0\n"
                     "dx0 = _n if not (_n > k_amax and _n > x0) else "
                     "(x0 if x0 > k_amax else k_amax)",
                     feedthrough=False, state_outputs=True)
    return make_block(code, name, inputs=adaptation.input_labels,
                      outputs=adaptation.output_labels, states=adaptation.state_labels,
                      params=dict(p), dt=dt)


def _sampled_plant_constants(cont: ct.InterconnectedSystem, dt: float, substeps: int,
                             params: dict) -> dict:
    """The constants of :func:`sampled_plant` (its ``setup``): ``k_step``, one
    period of the classical Runge-Kutta method on ``cont`` with u held, and
    ``k_out``, its outputs."""
    h = dt / substeps
    labels_x = cont.state_labels
    cont_params = {k: v for k, v in params.items() if k in cont.params}
    fs, why = fuse(cont, cont_params, inputs=True)
    if fs is None:          # a block from outside the toolbox: python-control's
        cont._update_params(cont_params)          # evaluation
        f, out = cont._rhs, cont._out
    else:
        f, out = fs.rhs, fs.outputs

    def step(t, x, u):
        x0 = x
        try:
            with np.errstate(over="ignore", invalid="ignore"):
                for i in range(substeps):
                    ti = t + i * h
                    k1 = f(ti, x, u)
                    k2 = f(ti + h / 2, x + h / 2 * k1, u)
                    k3 = f(ti + h / 2, x + h / 2 * k2, u)
                    k4 = f(ti + h, x + h * k3, u)
                    x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            finite = bool(np.isfinite(x).all())
        except SimulationError:
            finite = False
        if not finite:
            raise SimulationError(
                f"the sampled loop diverged between t = {t:.6g} s and {t + dt:.6g} s "
                f"with u = {float(u[0]):.6g} held over the period, from the state "
                f"{dict(zip(labels_x, np.round(x0, 6).tolist(), strict=True))}; a "
                f"shorter sample period than dt = {dt:g} s may help") from None
        return x

    return {"k_step": step, "k_out": out, "k_u0": np.zeros(1)}


def sampled_plant(plant: ct.NonlinearIOSystem, reference: ct.NonlinearIOSystem,
                  disturbance: ct.NonlinearIOSystem, dt: float, *,
                  substeps: int | None = None, name: str = "sampled_plant") -> ct.NonlinearIOSystem:
    """Plant, reference and disturbance sampled at ``dt`` with ``u`` held.

    The continuous blocks are wired into one system with input ``u`` and
    integrated over each period by the classical 4th-order Runge-Kutta method
    with ``substeps`` steps (default: steps of at most 1 ms).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, period ``dt``; input ``u``; outputs the plant's state
        signals, ``yr[0..n]`` and ``d`` at the sample times; states those of
        the plant and the reference.
    """
    dt = _check_dt(dt)
    for block, what in ((plant, "plant"), (reference, "reference"),
                        (disturbance, "disturbance")):
        if not isinstance(block, ct.NonlinearIOSystem):
            raise ValueError(f"{what} must be a control.NonlinearIOSystem, got "
                             f"{type(block).__name__}")
    if substeps is None:
        substeps = max(1, math.ceil(dt / 1e-3 - 1e-9))
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
    P, R, D = plant.name, reference.name, disturbance.name
    outs = ([f"{P}.{x}" for x in plant.output_labels] + [f"{R}.{y}" for y in
                                                          reference.output_labels]
            + [f"{D}.{disturbance.output_labels[0]}"])
    labels = list(plant.output_labels) + list(reference.output_labels) + ["d"]
    cont = ct.interconnect([plant, reference, disturbance],
                           connections=[[f"{P}.d", outs[-1]]],
                           inplist=[f"{P}.u"], inputs=["u"], outlist=outs, outputs=labels,
                           name=f"{name}_continuous")
    setup = functools.partial(_sampled_plant_constants, cont, dt, substeps)
    nx, ny = cont.nstates, len(labels)
    code = BlockCode(
        1, ny, nx, setup,
        "_o = k_out(t, X, k_u0)\n" + "\n".join(f"y{i} = float(_o[{i}])" for i in range(ny)),
        "_xn = k_step(t, X, np.array([u0]))\n"
        + "\n".join(f"dx{i} = float(_xn[{i}])" for i in range(nx)),
        feedthrough=False)
    return make_block(code, name, inputs=["u"], outputs=labels, states=cont.state_labels,
                      params=dict(cont.params), dt=dt)


def sampled_closed_loop(plant: ct.NonlinearIOSystem, reference: ct.NonlinearIOSystem,
                        controller: TrackingController, adaptation: ct.NonlinearIOSystem,
                        disturbance: ct.NonlinearIOSystem | None = None, *, dt: float,
                        substeps: int | None = None, name: str = "sampled_loop"
                        ) -> ct.InterconnectedSystem:
    """The tracking loop with the controller and adaptation law at period ``dt``.

    Same blocks as :func:`adaptive_hinf.closed_loop`; the result is a
    discrete-time :class:`control.InterconnectedSystem` of period ``dt``
    whose outputs carry the same names (sampled), simulated by
    :func:`adaptive_hinf.simulate` or :func:`control.input_output_response`
    on sample times ``0, dt, 2 dt, ...``.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(1, 0.3)
    >>> loop = ah.sampled_closed_loop(**s.blocks, dt=0.01)
    >>> loop.dt, loop.state_labels
    (0.01, ['sampled_plant_plant_x[0]', 'sampled_plant_plant_x[1]', 'adaptation_alpha_hat'])
    """
    from .signals import zero_disturbance

    if disturbance is None:
        disturbance = zero_disturbance()
    dt = _check_dt(dt)
    sp = sampled_plant(plant, reference, disturbance, dt, substeps=substeps)
    sc = sampled_controller(controller, dt)
    sa = sampled_adaptation_law(adaptation, dt)
    n = controller.order
    xs = list(plant.output_labels)
    S, C, A = sp.name, sc.name, sa.name
    connections = ([[f"{S}.u", f"{C}.u"]]
                   + [[f"{C}.x[{i}]", f"{S}.{xs[i]}"] for i in range(n)]
                   + [[f"{C}.yr[{k}]", f"{S}.yr[{k}]"] for k in range(n + 1)]
                   + [[f"{C}.alpha_hat", f"{A}.alpha_hat"],
                      [f"{A}.phi_s_norm", f"{C}.phi_s_norm"]])
    outlist = ([f"{S}.{x}" for x in xs] + [f"{S}.yr[{k}]" for k in range(n + 1)]
               + [f"{S}.d", f"{C}.u", f"{C}.s", f"{C}.phi_s_norm", f"{A}.alpha_hat"])
    outputs = xs + [f"yr[{k}]" for k in range(n + 1)] + ["d", "u", "s", "phi_s_norm",
                                                          "alpha_hat"]
    return ct.interconnect([sp, sc, sa], connections=connections, inplist=[],
                           outlist=outlist, outputs=outputs, name=name)
