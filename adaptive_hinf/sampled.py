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
import re
from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from ._checks import check_integer, check_positive
from ._codegen import BlockCode, make_block, rename
from ._errors import SimulationError
from ._fused import fuse
from .closed_loop import actuator_chain, closed_loop
from .controllers import TrackingController
from .signals import zero_disturbance

__all__ = ["sampled_closed_loop", "sampled_controller", "sampled_adaptation_law",
           "sampled_plant", "sampled_observer", "controller_side", "ControllerSide",
           "RK4_STEP_RATE"]


def _check_dt(dt) -> float:
    return check_positive(dt, "dt (sample period)")


def _check_substeps(substeps) -> int:
    return check_integer(substeps, "substeps", 1)


def _rk4_constants(setup, h: float, params: dict) -> dict:
    """The constants of a block discretised by :func:`_rk4_code`: its own and
    the step's ``h``, ``h / 2`` and ``h / 6``."""
    return {**setup(params), "k_rk_h": h, "k_rk_h2": h / 2, "k_rk_h6": h / 6}


def _rk4_code(code: BlockCode, dt: float, substeps: int) -> BlockCode:
    """A continuous-time block's templates as a discrete-time block of period
    ``dt``: the output template unchanged, the update one period of the
    classical Runge-Kutta method (``substeps`` steps of ``dt / substeps``,
    the inputs held), written out stage by stage with the operations of
    :func:`sampled_plant`'s step, so that the fused code, the compiled code
    and the exported C run the same arithmetic."""
    if code.uses_X:
        raise ValueError("a block whose templates read its state vector X cannot be "
                         "discretised here; write its update with x0, x1, ...")
    nx = code.nstates
    reads_y = bool(re.search(r"\by\d+\b", code.update))
    own = set(code.vectors)

    def stage(tag: str, time: str, state: list[str]) -> tuple[str, list[str]]:
        def mapping(kind, i, tok):
            if kind == "x":
                return state[i]
            if kind == "dx":
                return f"_{tag}d{i}"
            if kind == "y":
                return f"_{tag}y{i}"
            if kind == "tmp" and tok not in own:
                return f"_{tag}{tok}"
            return tok
        body = (code.output + "\n" if reads_y else "") + code.update
        text = re.sub(r"\bt\b", time, rename(body, mapping))
        return text, [f"_{tag}d{i}" for i in range(nx)]

    lines = []
    state = [f"x{i}" for i in range(nx)]
    for j in range(substeps):
        t0 = "t" if j == 0 else f"_rt{j}"
        if j:
            lines.append(f"_rt{j} = t + {j} * k_rk_h")
        lines.append(f"_rm{j} = {t0} + k_rk_h2")
        lines.append(f"_re{j} = {t0} + k_rk_h")
        text, k1 = stage(f"s{j}a", t0, state)
        lines.append(text)
        s2 = [f"_s{j}p{i}" for i in range(nx)]
        lines += [f"{s2[i]} = {state[i]} + k_rk_h2 * {k1[i]}" for i in range(nx)]
        text, k2 = stage(f"s{j}b", f"_rm{j}", s2)
        lines.append(text)
        s3 = [f"_s{j}q{i}" for i in range(nx)]
        lines += [f"{s3[i]} = {state[i]} + k_rk_h2 * {k2[i]}" for i in range(nx)]
        text, k3 = stage(f"s{j}c", f"_rm{j}", s3)
        lines.append(text)
        s4 = [f"_s{j}r{i}" for i in range(nx)]
        lines += [f"{s4[i]} = {state[i]} + k_rk_h * {k3[i]}" for i in range(nx)]
        text, k4 = stage(f"s{j}d", f"_re{j}", s4)
        lines.append(text)
        nxt = ([f"dx{i}" for i in range(nx)] if j == substeps - 1
               else [f"_s{j}n{i}" for i in range(nx)])
        lines += [f"{nxt[i]} = {state[i]} + k_rk_h6 * ({k1[i]} + 2.0 * {k2[i]} + "
                  f"2.0 * {k3[i]} + {k4[i]})" for i in range(nx)]
        state = nxt
    setup = functools.partial(_rk4_constants, code.setup, dt / substeps)
    described = {**code.descriptions, "k_rk_h": "Runge-Kutta step dt / substeps [s]",
                 "k_rk_h2": "half the Runge-Kutta step [s]",
                 "k_rk_h6": "a sixth of the Runge-Kutta step [s]"}
    return BlockCode(code.ninputs, code.noutputs, nx, setup, code.output,
                     "\n".join(lines), feedthrough=code.feedthrough,
                     vectors=dict(code.vectors), state_outputs=code.state_outputs,
                     stops=code.stops, descriptions=described)


#: the largest step ``h`` of the Runge-Kutta method times the fastest rate of a
#: discretised block (the spectral radius of its Jacobian at rest): RK4's local
#: error is then below ``(h rate)^5 / 120 = 3e-4`` of the state per step, far
#: inside its stability interval (``h rate < 2.78``)
RK4_STEP_RATE = 0.5


def fastest_rate(block: ct.NonlinearIOSystem) -> float:
    """The spectral radius of the block's state Jacobian at x = 0, u = 0, t = 0
    (central differences of its own update function)."""
    nx, nu = block.nstates, block.ninputs
    x0, u0 = np.zeros(nx), np.zeros(nu)
    J = np.empty((nx, nx))
    for i in range(nx):
        e = np.zeros(nx)
        e[i] = 1e-6
        J[:, i] = (np.asarray(block._rhs(0.0, x0 + e, u0), float)
                   - np.asarray(block._rhs(0.0, x0 - e, u0), float)) / 2e-6
    return float(np.max(np.abs(np.linalg.eigvals(J)))) if nx else 0.0


def _default_substeps(block: ct.NonlinearIOSystem, dt: float) -> int:
    """Steps of at most 1 ms and at most ``RK4_STEP_RATE / rate``."""
    rate = fastest_rate(block)
    # (the rate comes from differences: a relative margin keeps 2000.00003 1/s
    # at 1 ms from taking a fifth step)
    return max(1, math.ceil(dt / 1e-3 - 1e-9),
               math.ceil(dt * rate / RK4_STEP_RATE * (1 - 1e-6)))


def _sampled_dynamic(block: ct.NonlinearIOSystem, dt: float, substeps: int | None,
                     what: str) -> ct.NonlinearIOSystem:
    """A continuous-time block of the toolbox with states as a discrete-time
    block of period ``dt`` (:func:`_rk4_code`)."""
    code = getattr(block, "_code", None)
    if not isinstance(code, BlockCode):
        raise ValueError(f"{what} {block.name!r} is not a block of the toolbox (it has no "
                         "template), so it cannot be run at a sample period")
    steps = _default_substeps(block, dt) if substeps is None else _check_substeps(substeps)
    discrete = _rk4_code(code, dt, steps)
    sys = make_block(discrete, block.name, inputs=block.input_labels,
                     outputs=block.output_labels, states=block.state_labels,
                     params=dict(block.params), dt=dt)
    sys.substeps = steps
    _copy_kind(block, sys)
    return sys


def _copy_kind(block, sampled) -> None:
    """What a controller block says of itself (its kind, order, theorem), on
    its sampled block."""
    for attr in ("tracking_controller", "order", "theorem", "kind"):
        if hasattr(block, attr):
            setattr(sampled, attr, getattr(block, attr))


def sampled_observer(observer: ct.NonlinearIOSystem, dt: float, *,
                     substeps: int | None = None) -> ct.NonlinearIOSystem:
    """An observer (:mod:`adaptive_hinf.observers`) as a discrete-time block of period ``dt``.

    The measurement and the control are held over the period, and the
    observer's equations are integrated across it by the classical
    Runge-Kutta method in ``substeps`` steps, written out as straight-line code
    (so the same arithmetic runs in the fused, compiled and exported C code).

    Parameters
    ----------
    observer : control.NonlinearIOSystem
        A continuous-time observer of the toolbox, e.g.
        :func:`~adaptive_hinf.observers.high_gain_observer`.
    dt : float
        Sample period (s), > 0.
    substeps : int, optional
        Runge-Kutta steps per period.  Default: steps of at most 1 ms and at
        most ``RK4_STEP_RATE / rate``, ``rate`` the modulus of the fastest
        eigenvalue of the observer's error dynamics (a high-gain observer with
        epsilon = 5e-4 has rate 2000 1/s: 4 steps per millisecond).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, period ``dt``, with the observer's name, inputs (the
        measurements and ``u``), outputs and states (``xhat[0..n-1]`` for a
        high-gain observer) and parameters; its attribute ``substeps`` is the
        number of steps it takes per period.

    Raises
    ------
    ValueError
        For a block without the toolbox's template, a discrete-time block or
        one without states, a bad ``dt`` or ``substeps``.

    See Also
    --------
    adaptive_hinf.observers.high_gain_observer : an observer to sample.
    adaptive_hinf.sampled_closed_loop : runs it at the sample period.
    adaptive_hinf.sampled.controller_side : wires it before the controller.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> obs = ah.sampled_observer(ah.observers.high_gain_observer(2, limits=[1, 5]), 1e-3)
    >>> obs.dt, obs.substeps
    (0.001, 4)
    """
    dt = _check_dt(dt)
    if not isinstance(observer, ct.NonlinearIOSystem) or not observer.isctime():
        raise ValueError("observer must be a continuous-time block of the toolbox (e.g. "
                         f"observers.high_gain_observer), got {observer!r}")
    if observer.nstates == 0:
        raise ValueError(f"observer {observer.name!r} has no states")
    return _sampled_dynamic(observer, dt, substeps, "observer")


def sampled_controller(controller: TrackingController, dt: float, *,
                       substeps: int | None = None) -> ct.NonlinearIOSystem:
    """The controller block as a discrete-time block of period ``dt``.

    Same law, signals, name and parameters as ``controller``; evaluated at the
    sample times only (its output is held in between by the loop).  A
    controller with states of its own (the certainty-equivalence baseline)
    integrates them across the period as :func:`sampled_observer` does.

    Parameters
    ----------
    controller : TrackingController
        From :func:`hinf_controller` or :func:`adaptive_controller`, or a
        baseline of :mod:`adaptive_hinf.baselines`.
    dt : float
        Sample period (s), > 0.
    substeps : int, optional
        Runge-Kutta steps per period for a controller with states (see
        :func:`sampled_observer`).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, period ``dt``, with the controller's name, inputs
        (``x[0..n-1]``, ``yr[0..n]``, ``alpha_hat``), outputs (``u``, ``s``,
        ``phi_s_norm``) and parameters; static for the controllers of
        Theorems 1 and 2.

    Raises
    ------
    ValueError
        For a block that is not a controller of the toolbox, a bad ``dt``
        or ``substeps``.

    See Also
    --------
    adaptive_hinf.hinf_controller : a controller to sample.
    adaptive_hinf.sampled_adaptation_law : its adaptation law, sampled.
    adaptive_hinf.sampled_closed_loop : the whole loop, sampled.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> c = ah.paper.cart_pendulum_scenario(1, 0.3).blocks["controller"]
    >>> ah.sampled_controller(c, 1e-3).dt
    0.001
    """
    baseline = (getattr(controller, "tracking_controller", False) is True
                and isinstance(getattr(controller, "_code", None), BlockCode))
    if not (isinstance(controller, TrackingController) or baseline):
        raise ValueError("controller must come from hinf_controller, adaptive_controller or "
                         "adaptive_hinf.baselines")
    dt = _check_dt(dt)
    if controller.nstates:
        return _sampled_dynamic(controller, dt, substeps, "controller")
    sys = ct.nlsys(None, controller.outfcn, inputs=controller.input_labels,
                   outputs=controller.output_labels, params=dict(controller.params),
                   dt=dt, name=controller.name)
    sys._code = controller._code      # a static law: the same template
    _copy_kind(controller, sys)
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

    Parameters
    ----------
    adaptation : control.NonlinearIOSystem
        An adaptation law of :func:`adaptive_hinf.adaptation_law` (with its
        parameters ``gamma``, ``leakage`` and ``alpha_max``).
    dt : float
        Sample period (s), > 0.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, period ``dt``, with the law's name, input
        (``phi_s_norm``), output and state (``alpha_hat``) and parameters.

    Raises
    ------
    ValueError
        For a block that is not a law of :func:`adaptive_hinf.adaptation_law`
        or a bad ``dt``.

    See Also
    --------
    adaptive_hinf.adaptation_law : the continuous-time law.
    adaptive_hinf.sampled_controller : the controller it is sampled with.
    adaptive_hinf.sampled_closed_loop : the whole loop, sampled.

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
    described = {"k_a": "exp(-gamma leakage dt), 1 without leakage",
                 "k_b": "(1 - a) / leakage, gamma dt without leakage",
                 "k_amax": "alpha_max of the projection (inf: none)"}
    code = BlockCode(1, 1, 1, setup, "y0 = x0",
                     "_n = k_a * x0 + k_b * u0\n"
                     "dx0 = _n if not (_n > k_amax and _n > x0) else "
                     "(x0 if x0 > k_amax else k_amax)",
                     feedthrough=False, state_outputs=True,
                     descriptions=described)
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
                  substeps: int | None = None, actuator: Sequence | None = None,
                  sensor: ct.InputOutputSystem | None = None,
                  name: str = "sampled_plant") -> ct.NonlinearIOSystem:
    """Plant, reference and disturbance sampled at ``dt`` with ``u`` held.

    The continuous blocks are wired into one system with input ``u`` and
    integrated over each period by the classical 4th-order Runge-Kutta method
    with ``substeps`` steps (default: steps of at most 1 ms).

    Parameters
    ----------
    plant, reference, disturbance : control.NonlinearIOSystem
        As for :func:`adaptive_hinf.closed_loop`.
    dt : float
        Sample period (s), > 0.
    substeps : int, optional
        Runge-Kutta steps per period.
    actuator : sequence of blocks, optional
        Continuous-time actuator blocks between the held ``u`` and the plant
        (a lag, a rate limiter), in order.
    sensor : control.InputOutputSystem, optional
        n inputs (the plant's state), m outputs: what is measured.
    name : str, optional
        Block name, default ``'sampled_plant'``.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, period ``dt``; input ``u``; outputs the plant's state
        signals, ``yr[0..n]`` and ``d`` at the sample times, then with an
        actuator ``u_plant`` (what the plant receives) and with a sensor
        ``ym[0..m-1]``; states those of the plant, the reference and the
        actuator.  Its update raises :class:`~adaptive_hinf.SimulationError`
        when the state becomes non-finite within a period.

    Raises
    ------
    ValueError
        For a bad ``dt`` or ``substeps``, or a plant, reference or
        disturbance that is not a ``control.NonlinearIOSystem``.

    See Also
    --------
    adaptive_hinf.sampled_closed_loop : wires it with the sampled controller.
    adaptive_hinf.closed_loop : the continuous-time loop.
    adaptive_hinf.export.run_against_plant : runs the C controller against it.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(1, 0.3)
    >>> b = s.blocks
    >>> sp = ah.sampled_plant(b["plant"], b["reference"], b["disturbance"], 0.01)
    >>> sp.output_labels
    ['x[0]', 'x[1]', 'yr[0]', 'yr[1]', 'yr[2]', 'd']
    """
    dt = _check_dt(dt)
    for block, what in ((plant, "plant"), (reference, "reference"),
                        (disturbance, "disturbance")):
        if not isinstance(block, ct.NonlinearIOSystem):
            raise ValueError(f"{what} must be a control.NonlinearIOSystem, got "
                             f"{type(block).__name__}")
    substeps = (max(1, math.ceil(dt / 1e-3 - 1e-9)) if substeps is None
                else _check_substeps(substeps))
    actuators = list(actuator or [])
    P, R, D = plant.name, reference.name, disturbance.name
    outs = ([f"{P}.{x}" for x in plant.output_labels] + [f"{R}.{y}" for y in
                                                          reference.output_labels]
            + [f"{D}.{disturbance.output_labels[0]}"])
    labels = list(plant.output_labels) + list(reference.output_labels) + ["d"]
    connections = [[f"{P}.d", outs[-1]]]
    u_in = [f"{P}.u"]
    if actuators:
        u_in = [f"{actuators[0].name}.{actuators[0].input_labels[0]}"]
        for a, b in zip(actuators, actuators[1:] + [None], strict=True):
            out = f"{a.name}.{a.output_labels[0]}"
            connections.append([f"{P}.u" if b is None else f"{b.name}.{b.input_labels[0]}",
                                out])
        outs.append(f"{actuators[-1].name}.{actuators[-1].output_labels[0]}")
        labels.append("u_plant")
    blocks = [plant, reference, disturbance, *actuators]
    if sensor is not None:
        S = sensor.name
        connections += [[f"{S}.{sensor.input_labels[i]}", f"{P}.{x}"]
                        for i, x in enumerate(plant.output_labels)]
        outs += [f"{S}.{y}" for y in sensor.output_labels]
        labels += [f"ym[{j}]" for j in range(sensor.noutputs)]
        blocks.append(sensor)
    cont = ct.interconnect(blocks, connections=connections, inplist=[u_in], inputs=["u"],
                           outlist=outs, outputs=labels, name=f"{name}_continuous")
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


@dataclass(frozen=True)
class ControllerSide:
    """What runs at the sample period in a sampled loop: the blocks and their
    wiring, from the measurements and the reference to the held command.

    Made by :func:`~adaptive_hinf.sampled.controller_side`; the fields are kept
    as attributes of the same names (frozen).

    Parameters
    ----------
    blocks : tuple of control.NonlinearIOSystem
        Discrete-time: the observer (if any), the controller, the static
        actuator blocks applied before the hold (a saturation), the adaptation law.
    connections : list
        Their internal connections (:func:`control.interconnect`'s form).
    measurements : list of str
        The inputs the measurements go to (the controller's ``x[i]``, or the
        observer's measurement inputs), in order.
    references : list of str
        The controller's ``yr[0..n]`` inputs.
    command : str
        The signal held until the next sample (``block.signal``).
    signals : dict
        Further signals by their loop names (``u_cmd``, ``s``,
        ``phi_s_norm``, ``alpha_hat``, ``xhat[i]``).

    See Also
    --------
    adaptive_hinf.sampled.controller_side : makes it.
    adaptive_hinf.sampled_closed_loop : wires it with the sampled plant.
    adaptive_hinf.export.c_controller : writes it as C.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> b = ah.paper.scenario("cart_pendulum_case1_rho1").blocks
    >>> side = ah.sampled.controller_side(b["controller"], b["adaptation"], 1e-3)
    >>> [block.name for block in side.blocks], [block.dt for block in side.blocks]
    (['controller', 'adaptation'], [0.001, 0.001])
    >>> side.references
    ['controller.yr[0]', 'controller.yr[1]', 'controller.yr[2]']
    >>> side.signals["alpha_hat"]
    'adaptation.alpha_hat'
    """

    blocks: tuple
    connections: list
    measurements: list
    references: list
    command: str
    signals: dict


def _is_static_template(block) -> bool:
    code = getattr(block, "_code", None)
    return isinstance(code, BlockCode) and block.nstates == 0


def controller_side(controller: ct.NonlinearIOSystem, adaptation: ct.NonlinearIOSystem,
                    dt: float, *,
                    observer: ct.NonlinearIOSystem | None = None,
                    actuator: Sequence = (), substeps: int | None = None) -> ControllerSide:
    """The blocks of a sampled loop that run at the sample period.

    Used by :func:`~adaptive_hinf.sampled_closed_loop` and by
    :func:`adaptive_hinf.export.c_controller`, so that the exported code runs
    what the simulation ran.

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        A controller of the toolbox (:func:`~adaptive_hinf.sampled_controller` takes it).
    adaptation : control.NonlinearIOSystem
        Its adaptation law (:func:`adaptive_hinf.adaptation_law`: integrated
        exactly over the period; another law of the toolbox: by Runge-Kutta).
    dt : float
        Sample period (s).
    observer : control.NonlinearIOSystem, optional
        An observer of the toolbox (:func:`~adaptive_hinf.sampled_observer` takes it).
    actuator : sequence of blocks, optional
        The static blocks of the toolbox that lead the actuator chain (a
        saturation): they act on the command before the hold.
    substeps : int, optional
        Runge-Kutta steps per period of the blocks with states; default as
        for :func:`~adaptive_hinf.sampled_observer`.

    Returns
    -------
    ControllerSide
        The discrete-time blocks of period ``dt`` (observer, controller,
        static actuator blocks, adaptation law), their connections, the
        inputs of the measurements and the reference, the held command and
        the further signals.

    Raises
    ------
    ValueError
        For a controller, adaptation law or observer that is not a block of
        the toolbox, a bad ``dt`` or ``substeps``.

    See Also
    --------
    adaptive_hinf.sampled.ControllerSide : the object returned.
    adaptive_hinf.sampled_closed_loop : wires it with the sampled plant.
    adaptive_hinf.export.c_controller : writes it as C.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> b = ah.paper.scenario("cart_pendulum_case1_rho1").blocks
    >>> side = ah.sampled.controller_side(b["controller"], b["adaptation"], 1e-3)
    >>> side.command, side.measurements
    ('controller.u', ['controller.x[0]', 'controller.x[1]'])
    """
    sc = sampled_controller(controller, dt, substeps=substeps)
    keys = [f"{adaptation.name}.{k}" for k in ("gamma", "leakage", "alpha_max")]
    if all(k in getattr(adaptation, "params", {}) for k in keys):
        sa = sampled_adaptation_law(adaptation, dt)      # integrated exactly
    else:                                                # another law (a frozen one)
        sa = _sampled_dynamic(adaptation, dt, substeps, "adaptation")
    n = controller.order
    C, A = sc.name, sa.name
    blocks = [sc]
    connections = [[f"{C}.alpha_hat", f"{A}.alpha_hat"],
                   [f"{A}.phi_s_norm", f"{C}.phi_s_norm"]]
    command = f"{C}.u"
    for block in actuator:
        step = ct.nlsys(None, block.outfcn, inputs=block.input_labels,
                        outputs=block.output_labels, params=dict(block.params), dt=dt,
                        name=block.name)
        step._code = block._code
        connections.append([f"{block.name}.{block.input_labels[0]}", command])
        command = f"{block.name}.{block.output_labels[0]}"
        blocks.append(step)
    signals = {"u_cmd": f"{C}.u", "s": f"{C}.s", "phi_s_norm": f"{C}.phi_s_norm",
               "alpha_hat": f"{A}.alpha_hat"}
    if observer is None:
        measurements = [f"{C}.x[{i}]" for i in range(n)]
    else:
        so = sampled_observer(observer, dt, substeps=substeps)
        obs = so.name
        labels = list(so.input_labels)
        k_u = labels.index("u") if "u" in labels else len(labels) - 1
        measurements = [f"{obs}.{lab}" for k, lab in enumerate(labels) if k != k_u]
        connections.append([f"{obs}.{labels[k_u]}", f"{C}.u"])
        connections += [[f"{C}.x[{i}]", f"{obs}.{lab}"]
                        for i, lab in enumerate(so.output_labels)]
        signals.update({f"xhat[{i}]": f"{obs}.{lab}" for i, lab in enumerate(so.output_labels)})
        blocks.insert(0, so)
    blocks.append(sa)
    return ControllerSide(tuple(blocks), connections, measurements,
                          [f"{C}.yr[{k}]" for k in range(n + 1)], command, signals)


def split_actuator(actuator) -> tuple[list, list]:
    """The leading static blocks of the toolbox (they act before the hold) and
    the rest (continuous, integrated with the held command): the split
    :func:`~adaptive_hinf.sampled_closed_loop` and the C export share."""
    chain = actuator_chain(actuator)
    k = 0
    while k < len(chain) and _is_static_template(chain[k]):
        k += 1
    return chain[:k], chain[k:]


def sampled_closed_loop(plant: ct.NonlinearIOSystem, reference: ct.NonlinearIOSystem,
                        controller: TrackingController, adaptation: ct.NonlinearIOSystem,
                        disturbance: ct.NonlinearIOSystem | None = None, *, dt: float,
                        actuator: ct.InputOutputSystem | Sequence[ct.InputOutputSystem] | None
                        = None, sensor: ct.InputOutputSystem | None = None,
                        observer: ct.NonlinearIOSystem | None = None,
                        substeps: int | None = None, name: str = "sampled_loop"
                        ) -> ct.InterconnectedSystem:
    """The tracking loop with the controller and adaptation law at period ``dt``.

    Same blocks as :func:`adaptive_hinf.closed_loop`; the result is a
    discrete-time :class:`control.InterconnectedSystem` of period ``dt``
    whose outputs carry the same names (sampled), simulated by
    :func:`adaptive_hinf.simulate` or :func:`control.input_output_response`
    on sample times ``0, dt, 2 dt, ...``.

    What runs at the sample period: the observer (:func:`sampled_observer`),
    the controller, the leading static blocks of the actuator chain (a
    :func:`~adaptive_hinf.saturation`: applied to the command before the
    hold) and the adaptation law.  What is integrated with the command held:
    the plant, the reference, the disturbance, the rest of the actuator chain
    (a lag) and the sensor (:func:`sampled_plant`).

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        Inputs ``u``, ``d``; n outputs, the state X, as for
        :func:`adaptive_hinf.closed_loop`.
    reference : control.NonlinearIOSystem
        No inputs; outputs ``yr[0..n]``.
    controller : TrackingController
        From :func:`~adaptive_hinf.hinf_controller` or
        :func:`~adaptive_hinf.adaptive_controller`, or a baseline of
        :mod:`adaptive_hinf.baselines`; run at the sample period.
    adaptation : control.NonlinearIOSystem
        The adaptation law (:func:`~adaptive_hinf.adaptation_law`); run at
        the sample period.
    disturbance : control.NonlinearIOSystem, optional
        No inputs; output ``d``.  Default: ``d = 0``.
    dt : float
        Sample period (s), > 0.
    actuator : block or sequence of blocks, optional
        As for :func:`adaptive_hinf.closed_loop`.
    sensor : control.InputOutputSystem, optional
        As for :func:`adaptive_hinf.closed_loop`; sampled with the plant.
    observer : control.NonlinearIOSystem, optional
        As for :func:`adaptive_hinf.closed_loop`; run at the sample period.
    substeps : int, optional
        Runge-Kutta steps per period of the continuous part (default: steps
        of at most 1 ms) and of the observer (default: see :func:`sampled_observer`).
    name : str, optional
        System name, default ``'sampled_loop'``.

    Returns
    -------
    control.InterconnectedSystem
        Discrete-time, no inputs; the outputs of :func:`adaptive_hinf.closed_loop`
        (``u`` what the plant receives), and with an actuator ``u_cmd`` (the
        controller's output) and ``u_held``, the command held over each period
        (after the actuator's leading static blocks).  States: the sampled
        plant's (``sampled_plant_<block>_<state>``: plant, reference,
        disturbance, continuous actuator blocks), then the observer's, a
        controller's own (a baseline's) and the adaptation law's, each
        prefixed with its block name.

    Raises
    ------
    ValueError
        For a bad ``dt`` or ``substeps``, a block of the wrong kind or size
        (as :func:`adaptive_hinf.closed_loop` refuses), or an observer,
        controller or adaptation law that is not of the toolbox (it has no
        template to run at the sample period).

    See Also
    --------
    adaptive_hinf.closed_loop : the continuous-time loop of the same blocks.
    adaptive_hinf.sampled_plant : the continuous part, integrated with u held.
    adaptive_hinf.export.c_controller : the C code of its controller side.
    adaptive_hinf.export.sample_period_limit : the longest ``dt`` to try.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> s = ah.paper.cart_pendulum_scenario(1, 0.3)
    >>> loop = ah.sampled_closed_loop(**s.blocks, dt=0.01)
    >>> loop.dt, loop.state_labels
    (0.01, ['sampled_plant_plant_x[0]', 'sampled_plant_plant_x[1]', 'adaptation_alpha_hat'])
    """
    if disturbance is None:
        disturbance = zero_disturbance()
    dt = _check_dt(dt)
    # the same checks of the blocks as the continuous loop's
    closed_loop(plant, reference, controller, adaptation, disturbance, actuator=actuator,
                sensor=sensor, observer=observer)
    before, after = split_actuator(actuator)
    sp = sampled_plant(plant, reference, disturbance, dt, substeps=substeps,
                       actuator=after, sensor=sensor)
    side = controller_side(controller, adaptation, dt, observer=observer, actuator=before,
                           substeps=substeps if observer is None else None)
    n = controller.order
    xs = list(plant.output_labels)
    S = sp.name
    measured = ([f"{S}.{xs[i]}" for i in range(n)] if sensor is None
                else [f"{S}.ym[{j}]" for j in range(sensor.noutputs)])
    connections = ([[f"{S}.u", side.command]]
                   + [[m, measured[j]] for j, m in enumerate(side.measurements)]
                   + [[r, f"{S}.yr[{k}]"] for k, r in enumerate(side.references)]
                   + side.connections)
    u_plant = f"{S}.u_plant" if after else side.command
    sig = side.signals
    outlist = ([f"{S}.{x}" for x in xs] + [f"{S}.yr[{k}]" for k in range(n + 1)]
               + [f"{S}.d", u_plant, sig["s"], sig["phi_s_norm"], sig["alpha_hat"]])
    outputs = xs + [f"yr[{k}]" for k in range(n + 1)] + ["d", "u", "s", "phi_s_norm",
                                                          "alpha_hat"]
    if before or after:
        outlist += [sig["u_cmd"], side.command]
        outputs += ["u_cmd", "u_held"]
    if sensor is not None:
        outlist += measured
        outputs += ([f"xm[{i}]" for i in range(n)] if observer is None
                    else [f"ym[{j}]" for j in range(sensor.noutputs)])
    if observer is not None:
        outlist += [sig[f"xhat[{i}]"] for i in range(n)]
        outputs += [f"xhat[{i}]" for i in range(n)]
    return ct.interconnect([sp, *side.blocks], connections=connections, inplist=[],
                           outlist=outlist, outputs=outputs, name=name)
