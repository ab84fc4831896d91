"""Wiring of plant, reference, disturbance, controller and adaptation law."""

from __future__ import annotations

import control as ct
import numpy as np

from ._naming import as_real_array
from .controllers import TrackingController
from .signals import zero_disturbance

__all__ = ["closed_loop", "initial_state"]


def _check_block(block, what):
    if not isinstance(block, ct.NonlinearIOSystem):
        raise ValueError(f"{what} must be a control.NonlinearIOSystem, "
                         f"got {type(block).__name__}")


def closed_loop(plant: ct.NonlinearIOSystem, reference: ct.NonlinearIOSystem,
                controller: TrackingController, adaptation: ct.NonlinearIOSystem,
                disturbance: ct.NonlinearIOSystem | None = None, *,
                actuator: ct.NonlinearIOSystem | None = None,
                sensor: ct.NonlinearIOSystem | None = None,
                name: str = "closed_loop") -> ct.InterconnectedSystem:
    """Wire a tracking loop with :func:`control.interconnect`.

    ::

        reference --yr[0..n]--> controller --u--> plant --x[0..n-1]--> controller
        disturbance --d--> plant
        controller --phi_s_norm--> adaptation --alpha_hat--> controller

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        Inputs ``u``, ``d``; n outputs, the state X (e.g. :func:`cart_pendulum`).
    reference : control.NonlinearIOSystem
        No inputs; outputs ``yr[0..n]`` (e.g. :func:`sinusoid_reference`).
    controller : TrackingController
        From :func:`hinf_controller` or :func:`adaptive_controller`.
    adaptation : control.NonlinearIOSystem
        Input ``phi_s_norm``, output ``alpha_hat`` (:func:`adaptation_law`).
    disturbance : control.NonlinearIOSystem, optional
        No inputs; output ``d``.  Default: ``d = 0``.
    actuator : control.NonlinearIOSystem, optional
        One input (the controller's ``u``), one output (what the plant
        receives), e.g. :func:`saturation`.  Default: none.
    sensor : control.NonlinearIOSystem, optional
        n inputs (the plant's state), n outputs (what the controller reads),
        e.g. :func:`noisy_sensor`.  Default: none.
    name : str, optional
        System name, default ``'closed_loop'``.

    Returns
    -------
    control.InterconnectedSystem
        No inputs.  Outputs: the plant's state signals, ``yr[0..n]``, ``d``,
        ``u`` (the plant's input), ``s``, ``phi_s_norm`` and ``alpha_hat``;
        with an actuator also ``u_cmd`` (the controller's output), with a
        sensor also ``xm[0..n-1]`` (the measured state).  States: the
        plant's, the reference's (if any) and ``alpha_hat``, in the order of
        the blocks plant, reference, disturbance, sensor, controller,
        actuator, adaptation.  Every block
        keeps its own parameters: their keys are prefixed with the block name.

    Examples
    --------
    >>> import numpy as np
    >>> import adaptive_hinf as ah
    >>> loop = ah.closed_loop(
    ...     ah.cart_pendulum(), ah.sinusoid_reference(0.12, np.pi / 3, n=2),
    ...     ah.hinf_controller(ah.cart_pendulum_bounds(), [2, 2],
    ...                        [[20, 2], [2, 6]], r=1.0),
    ...     ah.adaptation_law(0.5), ah.sinusoid_disturbance(2.0, 5.0))
    >>> loop.state_labels
    ['plant_x[0]', 'plant_x[1]', 'adaptation_alpha_hat']
    """
    for block, what in ((plant, "plant"), (reference, "reference"),
                        (controller, "controller"), (adaptation, "adaptation")):
        _check_block(block, what)
    if not isinstance(controller, TrackingController):
        raise ValueError("controller must come from hinf_controller or adaptive_controller")
    if disturbance is None:
        disturbance = zero_disturbance()
    _check_block(disturbance, "disturbance")
    n = controller.order
    if plant.noutputs != n or plant.input_labels != ["u", "d"]:
        raise ValueError(f"plant must have inputs ['u', 'd'] and {n} outputs (the state) "
                         f"to match the controller; got inputs {plant.input_labels} and "
                         f"{plant.noutputs} outputs")
    if reference.ninputs != 0 or reference.noutputs != n + 1:
        raise ValueError(f"reference must have no inputs and {n + 1} outputs "
                         f"(yr and its derivatives up to order {n}); got "
                         f"{reference.ninputs} inputs and {reference.noutputs} outputs")
    if disturbance.ninputs != 0 or disturbance.noutputs != 1:
        raise ValueError("disturbance must have no inputs and one output d")
    if adaptation.ninputs != 1 or adaptation.noutputs != 1:
        raise ValueError("adaptation must have one input (phi_s_norm) and one output (alpha_hat)")
    if actuator is not None:
        _check_block(actuator, "actuator")
        if actuator.ninputs != 1 or actuator.noutputs != 1 or actuator.nstates:
            raise ValueError("actuator must be a static block with one input and one output")
    if sensor is not None:
        _check_block(sensor, "sensor")
        if sensor.ninputs != n or sensor.noutputs != n or sensor.nstates:
            raise ValueError(f"sensor must be a static block with {n} inputs and {n} outputs")
    blocks = [b for b in (plant, reference, disturbance, sensor, controller, actuator,
                          adaptation) if b is not None]
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise ValueError(f"the blocks need distinct names, got {names}")

    P, R, D, C, Ad = (b.name for b in (plant, reference, disturbance, controller, adaptation))
    xs = plant.output_labels
    yrs = reference.output_labels
    d_out = f"{D}.{disturbance.output_labels[0]}"
    if actuator is None:
        u_out = f"{C}.u"
        connections = [[f"{P}.u", u_out]]
    else:
        u_out = f"{actuator.name}.{actuator.output_labels[0]}"
        connections = [[f"{P}.u", u_out],
                       [f"{actuator.name}.{actuator.input_labels[0]}", f"{C}.u"]]
    connections.append([f"{P}.d", d_out])
    if sensor is None:
        measured = [f"{P}.{x}" for x in xs]
    else:
        S = sensor.name
        connections += [[f"{S}.{sensor.input_labels[i]}", f"{P}.{xs[i]}"] for i in range(n)]
        measured = [f"{S}.{y}" for y in sensor.output_labels]
    connections += [[f"{C}.x[{i}]", measured[i]] for i in range(n)]
    connections += [[f"{C}.yr[{k}]", f"{R}.{yrs[k]}"] for k in range(n + 1)]
    connections += [[f"{C}.alpha_hat", f"{Ad}.{adaptation.output_labels[0]}"],
                    [f"{Ad}.{adaptation.input_labels[0]}", f"{C}.phi_s_norm"]]
    outlist = ([f"{P}.{x}" for x in xs] + [f"{R}.{y}" for y in yrs]
               + [d_out, u_out, f"{C}.s", f"{C}.phi_s_norm",
                  f"{Ad}.{adaptation.output_labels[0]}"])
    outputs = (list(xs) + [f"yr[{k}]" for k in range(n + 1)]
               + ["d", "u", "s", "phi_s_norm", "alpha_hat"])
    if actuator is not None:
        outlist.append(f"{C}.u")
        outputs.append("u_cmd")
    if sensor is not None:
        outlist += measured
        outputs += [f"xm[{i}]" for i in range(n)]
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
