"""Wiring of plant, reference, disturbance, controller, adaptation law and, optionally,
actuators, a sensor and an observer."""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from ._checks import as_real_array
from .controllers import TrackingController
from .signals import zero_disturbance

__all__ = ["closed_loop", "initial_state"]


def _check_block(block, what):
    if not isinstance(block, ct.NonlinearIOSystem):
        raise ValueError(f"{what} must be a control.NonlinearIOSystem, "
                         f"got {type(block).__name__}")


def _as_block(block, what):
    """A python-control block as the loop holds it: a transfer function
    becomes the ``StateSpace`` that ``control.interconnect`` would make of it,
    keeping its name and signal names."""
    if isinstance(block, ct.TransferFunction):
        return ct.ss(block, name=block.name, inputs=block.input_labels,
                     outputs=block.output_labels)
    _check_block(block, what)
    return block


def _controller_order(controller) -> str:
    """``'the controller is for a plant of order n (K has n entries, P is n x n)'``,
    the words the order checks blame the controller's side with."""
    n = controller.order
    K, P = getattr(controller, "K", None), getattr(controller, "P", None)
    if K is not None and P is not None:
        return (f"the controller {controller.name!r} is for a plant of order {n} (its K has "
                f"{np.size(K)} entries, its P is {np.shape(P)[0]} x {np.shape(P)[0]})")
    return f"the controller {controller.name!r} is for a plant of order {n}"


def actuator_chain(actuator) -> list:
    """The actuator blocks of a loop, in order, checked (one input, one output,
    continuous-time); a transfer function as the state-space block it becomes."""
    if actuator is None:
        return []
    chain = list(actuator) if isinstance(actuator, (list, tuple)) else [actuator]
    if not chain:
        raise ValueError("actuator must be a block or a non-empty sequence of blocks")
    out = []
    for k, block in enumerate(chain):
        what = "actuator" if len(chain) == 1 else f"actuator[{k}]"
        block = _as_block(block, what)
        if block.ninputs != 1 or block.noutputs != 1:
            raise ValueError(f"{what} must have one input and one output, got "
                             f"{block.ninputs} inputs and {block.noutputs} outputs")
        if not block.isctime():
            raise ValueError(f"{what} must be a continuous-time block (dt = 0), "
                             f"got dt = {block.dt}")
        out.append(block)
    return out


def closed_loop(plant: ct.NonlinearIOSystem, reference: ct.NonlinearIOSystem,
                controller: TrackingController, adaptation: ct.NonlinearIOSystem,
                disturbance: ct.NonlinearIOSystem | None = None, *,
                actuator: ct.InputOutputSystem | Sequence[ct.InputOutputSystem] | None = None,
                sensor: ct.InputOutputSystem | None = None,
                observer: ct.InputOutputSystem | None = None,
                name: str = "closed_loop") -> ct.InterconnectedSystem:
    """Wire a tracking loop with :func:`control.interconnect`.

    ::

        reference --yr[0..n]--> controller --u_cmd--> actuator --u--> plant
        plant --x[0..n-1]--> sensor --y[0..m-1]--> observer --xhat[0..n-1]--> controller
        controller --u_cmd--> observer
        disturbance --d--> plant
        controller --phi_s_norm--> adaptation --alpha_hat--> controller

    Each of actuator, sensor and observer is optional: without an actuator
    the plant receives the controller's u, without a sensor the observer (or
    the controller) reads the plant's state, without an observer the
    controller reads the sensor's outputs (which must then be n).

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        Inputs ``u``, ``d``; n outputs, the state X (e.g. :func:`cart_pendulum`).
    reference : control.NonlinearIOSystem
        No inputs; outputs ``yr[0..n]`` (e.g. :func:`sinusoid_reference`).
    controller : TrackingController
        From :func:`hinf_controller` or :func:`adaptive_controller`, or a
        baseline of :mod:`adaptive_hinf.baselines` (any block with the
        attribute ``tracking_controller = True``, the attribute ``order`` = n
        and the controllers' signals).
    adaptation : control.NonlinearIOSystem
        Input ``phi_s_norm``, output ``alpha_hat`` (:func:`adaptation_law`).
    disturbance : control.NonlinearIOSystem, optional
        No inputs; output ``d``.  Default: ``d = 0``.
    actuator : block or sequence of blocks, optional
        One input (the controller's ``u``), one output (what the plant
        receives), static or dynamic, continuous-time: a toolbox block
        (:func:`saturation`, :func:`rate_limiter`), a ``control.tf`` or
        ``control.ss`` (a lag ``ct.tf([50], [1, 50])``), any
        ``control.NonlinearIOSystem``.  A sequence is a chain applied in
        order (``[saturation(3.5), lag]``: saturation, then the lag).
        Default: none.
    sensor : control.NonlinearIOSystem, optional
        n inputs (the plant's state, in order), m outputs (the
        measurements), e.g. :func:`noisy_sensor` (m = n), or the angle alone
        ``ct.ss([], [], [], [[1, 0]], inputs=2, outputs=['y[0]'], name='sensor')``
        (m = 1, with an observer).  Default: none (the state itself).
    observer : control.NonlinearIOSystem, optional
        m + 1 inputs, the measurements in order and the control (the input
        named ``u``, else the last one), n outputs, the estimate ``xhat``
        the controller reads in place of X; e.g.
        :func:`observers.high_gain_observer`.  It receives the controller's
        command (``u_cmd``, before the actuator).  Default: none.
    name : str, optional
        System name, default ``'closed_loop'``.

    Returns
    -------
    control.InterconnectedSystem
        No inputs.  Outputs: the plant's state signals, ``yr[0..n]``, ``d``,
        ``u`` (the plant's input), ``s``, ``phi_s_norm`` and ``alpha_hat``;
        with an actuator also ``u_cmd`` (the controller's output); with a
        sensor also its outputs, ``xm[0..n-1]`` without an observer and
        ``ym[0..m-1]`` with one; with an observer also ``xhat[0..n-1]``.
        States: those of the blocks in the order plant, reference,
        disturbance, sensor, observer, controller, actuator(s), adaptation
        (``initial_state`` takes them by block name; ``print(loop)`` lists
        every block and connection).  Every block keeps its own parameters:
        their keys are prefixed with the block name.

    Raises
    ------
    ValueError
        For a block that is not a python-control block of the right kind or
        size, naming it: a controller that is not of Theorem 1 or 2 or a
        baseline; a plant whose inputs are not ``['u', 'd']`` or whose order
        differs from the controller's; a reference with inputs or other than
        n + 1 outputs; a disturbance or adaptation law of the wrong size; an
        actuator that is not one-input one-output continuous-time; a sensor
        without n inputs (or, without an observer, n outputs); an observer
        without n outputs and m + 1 inputs; a discrete-time sensor or
        observer; blocks with the same name.

    See Also
    --------
    adaptive_hinf.initial_state : its state vector from per-block values.
    adaptive_hinf.simulate : simulate the loop.
    adaptive_hinf.sampled_closed_loop : the same loop at a sample period.
    adaptive_hinf.hinf_controller : the controller of Theorem 1.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import adaptive_hinf as ah
    >>> loop = ah.closed_loop(
    ...     ah.cart_pendulum(), ah.sinusoid_reference(0.12, np.pi / 3, n=2),
    ...     ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2],
    ...                        [[20, 2], [2, 6]], r=1.0),
    ...     ah.adaptation_law(0.5), ah.sinusoid_disturbance(2.0, 5.0))
    >>> loop.state_labels
    ['plant_x[0]', 'plant_x[1]', 'adaptation_alpha_hat']

    Output feedback through a first-order actuator lag, the angle alone
    measured and a high-gain observer:

    >>> loop = ah.closed_loop(
    ...     ah.cart_pendulum(), ah.sinusoid_reference(0.12, np.pi / 3, n=2),
    ...     ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2],
    ...                        [[20, 2], [2, 6]], r=1.0),
    ...     ah.adaptation_law(0.5),
    ...     actuator=ct.tf([50], [1, 50], name="lag"),
    ...     sensor=ct.ss([], [], [], [[1, 0]], inputs=2, outputs=["y[0]"], name="sensor"),
    ...     observer=ah.observers.high_gain_observer(2, limits=[1.0, 5.0]))
    >>> loop.state_labels  # doctest: +NORMALIZE_WHITESPACE
    ['plant_x[0]', 'plant_x[1]', 'observer_xhat[0]', 'observer_xhat[1]', 'lag_x[0]',
     'adaptation_alpha_hat']
    """
    for block, what in ((plant, "plant"), (reference, "reference"),
                        (controller, "controller"), (adaptation, "adaptation")):
        _check_block(block, what)
    if not (isinstance(controller, TrackingController)
            or getattr(controller, "tracking_controller", False) is True):
        raise ValueError("controller must come from hinf_controller, adaptive_controller or "
                         "adaptive_hinf.baselines (a block with tracking_controller = True "
                         "and the controllers' signals)")
    if disturbance is None:
        disturbance = zero_disturbance()
    _check_block(disturbance, "disturbance")
    n = controller.order
    ctrl_is = _controller_order(controller)
    if plant.input_labels != ["u", "d"]:
        raise ValueError(f"plant must have the inputs ['u', 'd'] (the control and the "
                         f"disturbance), got {plant.input_labels}")
    if plant.noutputs != n:
        raise ValueError(
            f"the plant is of order {plant.noutputs} ({plant.noutputs} outputs, its state) "
            f"but {ctrl_is}: plant and controller must be for the same order n; build the "
            f"controller for this plant (K of {plant.noutputs} entries, P "
            f"{plant.noutputs} x {plant.noutputs}, bounds of its state), or take the plant "
            "the controller was designed for")
    if reference.ninputs != 0:
        raise ValueError(f"reference must have no inputs, got {reference.ninputs}")
    if reference.noutputs != n + 1:
        m = reference.noutputs
        raise ValueError(
            f"reference has {m} outputs (yr and its derivatives up to order {m - 1}, for a "
            f"plant of order {m - 1}) but {ctrl_is} and reads yr, ..., yr^({n}) "
            f"({n + 1} outputs); build the reference with n = {n}")
    if disturbance.ninputs != 0 or disturbance.noutputs != 1:
        raise ValueError("disturbance must have no inputs and one output d")
    if adaptation.ninputs != 1 or adaptation.noutputs != 1:
        raise ValueError("adaptation must have one input (phi_s_norm) and one output (alpha_hat)")
    actuators = actuator_chain(actuator)
    m = n
    if sensor is not None:
        sensor = _as_block(sensor, "sensor")
        m = sensor.noutputs
        if sensor.ninputs != n:
            raise ValueError(f"sensor has {sensor.ninputs} inputs but the plant is of order "
                             f"{n} ({ctrl_is}): the sensor must have {n} inputs, the plant's "
                             "state")
        if observer is None and m != n:
            raise ValueError(f"sensor must have {n} outputs (the state the controller reads) "
                             f"without an observer, got {m}; give an observer= to estimate "
                             "the state from fewer measurements")
        if m < 1:
            raise ValueError("sensor must have at least one output")
    if observer is not None:
        observer = _as_block(observer, "observer")
        if observer.noutputs != n:
            raise ValueError(f"observer has {observer.noutputs} outputs (an estimate of a "
                             f"state of order {observer.noutputs}) but {ctrl_is} and reads "
                             f"{n} states: build the observer for order {n}")
        if observer.ninputs != m + 1:
            raise ValueError(f"observer must have {m + 1} inputs (the {m} measurement(s) "
                             f"{'of the sensor' if sensor is not None else '(the state)'} "
                             f"and u) and {n} outputs (the estimated state); got "
                             f"{observer.ninputs} inputs and {observer.noutputs} outputs")
    for block, what in ((sensor, "sensor"), (observer, "observer")):
        if block is not None and not block.isctime():
            raise ValueError(f"{what} must be a continuous-time block, got dt = {block.dt}")
    blocks = [b for b in (plant, reference, disturbance, sensor, observer, controller,
                          *actuators, adaptation) if b is not None]
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise ValueError(f"the blocks need distinct names, got {names}")

    P, R, D, C, Ad = (b.name for b in (plant, reference, disturbance, controller, adaptation))
    xs = plant.output_labels
    yrs = reference.output_labels
    d_out = f"{D}.{disturbance.output_labels[0]}"
    connections = []
    u_out = f"{C}.u"
    for block in actuators:
        connections.append([f"{block.name}.{block.input_labels[0]}", u_out])
        u_out = f"{block.name}.{block.output_labels[0]}"
    connections.append([f"{P}.u", u_out])
    connections.append([f"{P}.d", d_out])
    if sensor is None:
        measured = [f"{P}.{x}" for x in xs]
    else:
        S = sensor.name
        connections += [[f"{S}.{sensor.input_labels[i]}", f"{P}.{xs[i]}"] for i in range(n)]
        measured = [f"{S}.{y}" for y in sensor.output_labels]
    if observer is None:
        state_read = measured
    else:
        obs = observer.name
        labels = list(observer.input_labels)
        k_u = labels.index("u") if "u" in labels else m
        y_in = [lab for k, lab in enumerate(labels) if k != k_u]
        connections += [[f"{obs}.{y_in[j]}", measured[j]] for j in range(m)]
        connections.append([f"{obs}.{labels[k_u]}", f"{C}.u"])
        state_read = [f"{obs}.{lab}" for lab in observer.output_labels]
    connections += [[f"{C}.x[{i}]", state_read[i]] for i in range(n)]
    connections += [[f"{C}.yr[{k}]", f"{R}.{yrs[k]}"] for k in range(n + 1)]
    connections += [[f"{C}.alpha_hat", f"{Ad}.{adaptation.output_labels[0]}"],
                    [f"{Ad}.{adaptation.input_labels[0]}", f"{C}.phi_s_norm"]]
    outlist = ([f"{P}.{x}" for x in xs] + [f"{R}.{y}" for y in yrs]
               + [d_out, u_out, f"{C}.s", f"{C}.phi_s_norm",
                  f"{Ad}.{adaptation.output_labels[0]}"])
    outputs = (list(xs) + [f"yr[{k}]" for k in range(n + 1)]
               + ["d", "u", "s", "phi_s_norm", "alpha_hat"])
    if actuators:
        outlist.append(f"{C}.u")
        outputs.append("u_cmd")
    if sensor is not None:
        outlist += measured
        outputs += ([f"xm[{i}]" for i in range(n)] if observer is None
                    else [f"ym[{j}]" for j in range(m)])
    if observer is not None:
        outlist += state_read
        outputs += [f"xhat[{i}]" for i in range(n)]
    return ct.interconnect(
        blocks, connections=connections, inplist=[], outlist=outlist, outputs=outputs,
        name=name)


def initial_state(system: ct.InterconnectedSystem, values: dict) -> np.ndarray:
    """Full state vector of an interconnected system from per-block values.

    Parameters
    ----------
    system : control.InterconnectedSystem
        E.g. from :func:`closed_loop`.
    values : dict
        Block name -> initial state of that block (a scalar or sequence).
        Blocks not named start at zero.

    Returns
    -------
    numpy.ndarray
        The states of ``system``, block by block in the order of
        ``system.syslist`` (the order of ``system.state_labels``).

    Raises
    ------
    ValueError
        If ``system`` is not a ``control.InterconnectedSystem``, ``values``
        is not a dict, names a block the system does not have or one without
        states, or gives a block a value of the wrong length or not finite.

    See Also
    --------
    adaptive_hinf.closed_loop : the loop whose state it builds.
    adaptive_hinf.simulate : simulate from this state.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> loop = ah.closed_loop(
    ...     ah.cart_pendulum(), ah.sinusoid_reference(0.12, np.pi / 3, n=2),
    ...     ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2],
    ...                        [[20, 2], [2, 6]], r=1.0),
    ...     ah.adaptation_law(0.5))
    >>> ah.initial_state(loop, {"plant": [0.05, 0.0]})
    array([0.05, 0.  , 0.  ])
    """
    if not isinstance(system, ct.InterconnectedSystem):
        raise ValueError(f"system must be a control.InterconnectedSystem (e.g. from "
                         f"closed_loop), got {type(system).__name__}")
    if not isinstance(values, dict):
        raise ValueError(f"values must be a dict of block name -> initial state, "
                         f"got {type(values).__name__}")
    known = {b.name: b for b in system.syslist}
    unknown = set(values) - set(known)
    if unknown:
        raise ValueError(f"no block named {sorted(unknown)} in {system.name}; "
                         f"blocks are {list(known)}")
    parts = []
    for block in system.syslist:
        if block.nstates == 0:
            if block.name in values:
                raise ValueError(f"block {block.name!r} has no states")
            continue
        v = np.atleast_1d(as_real_array(values.get(block.name, 0.0),
                                        f"initial state of block {block.name!r}"))
        if v.shape == (1,) and block.nstates > 1 and block.name not in values:
            v = np.zeros(block.nstates)
        if v.shape != (block.nstates,):
            raise ValueError(f"initial state of block {block.name!r} must have "
                             f"{block.nstates} values, got {v.size}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"initial state of block {block.name!r} is not finite: {v}")
        parts.append(v)
    return np.concatenate(parts) if parts else np.zeros(0)
