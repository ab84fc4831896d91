"""Robustness studies: Monte-Carlo over the uncertain quantities, grids of design values.

* :func:`monte_carlo`: ``n`` runs of a scenario, each with the uncertain
  quantities (masses, parameter trajectories, disturbance, initial states)
  drawn afresh from a table of distributions;
* :func:`grid`: one run for every combination of design values (``rho``,
  ``gamma``, ``delta1``, ..., ``poles``, ``smoothing_floor``);

both returning a :class:`SweepResult`: one record per run (the drawn or
gridded values, the metrics of :func:`adaptive_hinf.tracking_metrics`,
whether it succeeded and why not) and the tracking error of every run on a
common time grid.

A run is described by what rebuilds it, the scenario's
``Scenario.recipe`` (its factory as
``'module:function'`` and plain keyword values) with the drawn or gridded
values merged in, so it pickles with the standard :mod:`pickle` and runs the
same in this process, in a :class:`concurrent.futures.ProcessPoolExecutor`
or on a dask cluster (``dask.distributed.Client(...).get_executor()``).
Each Monte-Carlo run draws from its own seed, spawned from
``numpy.random.SeedSequence(seed)``; each quantity from its own stream of
that seed, so the same seed gives the same records whatever executes them,
and replacing one distribution leaves the draws of the others unchanged.
The factory must be importable where the runs execute (a function of a module
on the workers' path, not one defined in a notebook cell, for worker processes
that are spawned rather than forked and for dask).

A scenario built from blocks, with no recipe (a plant of one's own wired with
:func:`adaptive_hinf.closed_loop` into a ``Scenario``), needs no factory: the
scenario itself is pickled to the workers and each run varies it
(:meth:`adaptive_hinf.scenario.Scenario.varied`): the loop's python-control
parameters by name (``'adaptation.gamma'``, ``'controller.delta1'``, ...) and
the plant's ``initial_state``.  Its functions must pickle (defined with ``def``
at module level, or given as expressions); with worker processes that are
spawned, or with dask, the module that defines them must be importable there.

With ``out=PATH`` every record is appended to a JSON-lines file as its run
finishes; ``resume=True`` runs only the missing ones.
"""

from __future__ import annotations

import inspect

from . import _checks, _families, _runs
from ._distributions import Normal, Uniform
from ._families import register_family, unregister_family
from ._store import SweepInterrupted, SweepResult
from ._sweeps import grid, monte_carlo

__all__ = ["monte_carlo", "grid", "SweepResult", "SweepInterrupted", "Uniform", "Normal",
           "register_family", "unregister_family", "DEFAULT_PERTURBATIONS", "ERROR_SAMPLES",
           "METRICS", "ENGINES"]

#: Samples of the common time grid of ``SweepResult.errors`` (every 10th of
#: the 2001 samples the metrics are computed on).
ERROR_SAMPLES = _runs.ERROR_SAMPLES
#: The metrics of every record (those of ``metrics.json``).
METRICS = _runs.METRICS
#: Default budget of right-hand-side evaluations of each run of a sweep.
DEFAULT_MAX_EVALUATIONS = _runs.DEFAULT_MAX_EVALUATIONS
#: The engines of :func:`monte_carlo` and :func:`grid`.
ENGINES = _checks.ENGINES
#: Default perturbation tables, by scenario factory.  Cart-pendulum (paper
#: value in brackets): ``cart_mass_amplitude`` U(0, 0.25) kg [0.1],
#: ``cart_mass_frequency`` U(0.5, 10) rad/s [2], ``pole_mass_scale`` U(0.5, 2)
#: [1], ``disturbance_amplitude`` U(0, 5) [2], ``disturbance_frequency``
#: U(1, 20) rad/s [5], ``initial_state`` U([-0.5, -1], [0.5, 1]) [(0.05, 0)].
#: Genesio-Tesi: ``theta_mean`` U([-2, 0, 0], [2, 4, 2.4]) [(0, 2, 1.2)],
#: ``theta_amplitude`` U(0, [9, 3, 1.5]) [(6, 2, 1)], ``theta_frequency``
#: U(0.5, 2) rad/s [1], ``theta_phase`` U(0, 2 pi) [(0, pi/2, pi)],
#: ``drive_initial_state`` U([-1, -2, 0], [1, 0, 2]) [(0, -1, 1)].
DEFAULT_PERTURBATIONS = _families.DEFAULT_PERTURBATIONS

# The public objects are this namespace's: their pages, doctests and pickles name it.
for _obj in (monte_carlo, grid, register_family, unregister_family, SweepResult,
             SweepInterrupted, Uniform, Normal):
    _obj.__module__ = __name__
    for _member in vars(_obj).values() if inspect.isclass(_obj) else ():
        if inspect.isfunction(_member):
            _member.__module__ = __name__
del _obj, _member
