"""The records of a sweep: their JSON-lines file, :class:`SweepResult` and
:class:`SweepInterrupted`."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..simulate import plant_units
from ._distributions import bounds_array
from ._runs import ERROR_SAMPLES, METRICS

if TYPE_CHECKING:
    import pandas

# the first line of a sweep's file says so
FORMAT = "adaptive_hinf.sweep/1"


# --- plain data: JSON round trip, comparison -----------------------------------------

def encode(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        # a record (a factory's design values): its fields
        return {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, complex):
        return {"__complex__": [value.real, value.imag]}
    if isinstance(value, (list, tuple)):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        return {k: encode(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return encode(value.tolist())
    if isinstance(value, np.generic):
        return encode(value.item())
    return value


def decode(value):
    if isinstance(value, dict):
        if set(value) == {"__complex__"}:
            return complex(*value["__complex__"])
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    return value


def plain(value):
    """The JSON form of a value (lists for tuples), for comparisons."""
    return decode(json.loads(json.dumps(encode(value))))


# --- the result ----------------------------------------------------------------------

@dataclass
class SweepResult:
    """The records of a :func:`monte_carlo` or :func:`grid` sweep.

    Made by the sweeps (not meant to be built by hand); each parameter is kept
    as the attribute of the same name.

    Parameters
    ----------
    kind : {'monte_carlo', 'grid'}
        Which sweep made it.
    scenario : str
        The scenario's name.
    factory : str
        Its factory, ``'module:function'``.
    parameters : tuple of str
        The drawn or gridded quantities (keywords of the factory).
    records : list of dict
        One per run, in run order: ``'run'``, the values of ``parameters``,
        ``'feasible'`` (False: the scenario could not be built with these
        values, e.g. (6) or the Hurwitz test fails; ``'message'`` says why),
        ``'success'``, ``'message'`` (why a run failed), ``'outside_design_set'``
        and ``'design_set_violation'`` (a draw leaving the set the bounds
        were designed for), the metrics :data:`METRICS` (NaN when the run
        failed) and ``'warnings'``.
    time : numpy.ndarray
        The common time grid, :data:`ERROR_SAMPLES` uniform samples on [0, T].
    errors : numpy.ndarray
        Tracking error ``E`` of every run on ``time``, shape (runs,
        components, samples); NaN for failed runs.
    seed : int or None, optional
        The Monte-Carlo seed (None for a grid, the default).
    T : float, optional
        The horizon (s); default NaN.
    integrator : str or None, optional
        The runs' integrator (``simulate``'s ``integrator``; None, the
        default: its default).
    error_units : tuple of str or None, optional
        The unit of each component of ``errors`` (the plant's state units,
        from its family); None, the default, when unknown.
    input_unit : str or None, optional
        The unit of the control input (of ``max_abs_u``); None, the default,
        when unknown.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : the Monte-Carlo sweep.
    adaptive_hinf.sweep.grid : the grid sweep.
    adaptive_hinf.plotting.plot_error_envelope : the errors over the runs.
    adaptive_hinf.plotting.plot_metric_histograms : the metrics over the runs.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]}, T=0.5,
    ...                     progress=False)
    >>> [r["gamma"] for r in res.records], res.errors.shape
    ([0.5, 2.0], (2, 1, 201))
    """

    kind: str
    scenario: str
    factory: str
    parameters: tuple
    records: list
    time: np.ndarray
    errors: np.ndarray
    seed: int | None = None
    T: float = math.nan
    integrator: str | None = None
    error_units: tuple | None = None
    input_unit: str | None = None
    _columns: list = field(default_factory=list, repr=False, init=False)

    def __len__(self) -> int:
        return len(self.records)

    def __repr__(self) -> str:
        c = self.counts()
        return (f"SweepResult({self.kind}, {self.scenario!r}, {c['runs']} runs: "
                f"{c['succeeded']} succeeded, {c['failed']} failed, "
                f"{c['infeasible']} infeasible, {c['outside_design_set']} outside the "
                "design set)")

    def counts(self) -> dict:
        """How many runs succeeded, failed, were infeasible or left the design set.

        Returns
        -------
        dict
            ``{'runs', 'succeeded', 'failed', 'infeasible',
            'outside_design_set'}``, each an int: all runs; those that
            succeeded; those feasible whose run failed; those whose scenario
            could not be built (``'feasible'`` False); those whose draw left
            the design set.

        See Also
        --------
        SweepResult.summary : The quantiles of the metrics, with these counts.
        SweepResult.column : One field of every record.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("genesio_tesi", {"poles": [[-1, -2, -3], [1, -2, -3]]},
        ...                     T=0.5, progress=False)
        >>> res.counts()["infeasible"]
        1
        """
        recs = self.records
        return {"runs": len(recs),
                "succeeded": sum(bool(r["success"]) for r in recs),
                "failed": sum(bool(r["feasible"]) and not r["success"] for r in recs),
                "infeasible": sum(not r["feasible"] for r in recs),
                "outside_design_set": sum(bool(r["outside_design_set"]) for r in recs)}

    def column(self, name: str) -> np.ndarray:
        """One field of every record as an array (floats; NaN where missing).

        Parameters
        ----------
        name : str
            A key of the records: ``'run'``, one of ``parameters``, a metric
            of :data:`METRICS`, ``'success'``, ...

        Returns
        -------
        numpy.ndarray
            One value per run, in run order: floats (None becomes NaN), or
            objects when the values are not numbers (e.g. vectors, text).

        Raises
        ------
        ValueError
            If `name` is not a field of the records (or there are none).

        See Also
        --------
        SweepResult.rows : Every field of every record, vectors flattened.
        SweepResult.summary : The quantiles of the metric columns.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> res.column("gamma")
        array([0.5, 2. ])
        """
        if not isinstance(name, str) or not self.records or name not in self.records[0]:
            known = list(self.records[0]) if self.records else []
            raise ValueError(f"no field {name!r} in the records; fields are {known}")
        vals = [r[name] for r in self.records]
        try:
            return np.asarray([math.nan if v is None else v for v in vals], dtype=float)
        except (TypeError, ValueError):
            return np.asarray(vals, dtype=object)

    def rows(self) -> list[dict]:
        """The records as flat rows, one column per number.

        A vector value ``x`` becomes the columns ``x[0]``, ``x[1]``, ...; a
        non-real one (e.g. complex poles) stays one column, as text.

        Returns
        -------
        list of dict
            One row per run, in run order: ``{column: value}``.

        See Also
        --------
        SweepResult.to_pandas : These rows as a data frame.
        SweepResult.to_csv : These rows written to a CSV file.
        SweepResult.column : One field of every record, as an array.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.monte_carlo("cart_pendulum_case1_rho1", 1, seed=0, T=0.5,
        ...                            progress=False)
        >>> [k for k in res.rows()[0] if k.startswith("initial_state")]
        ['initial_state[0]', 'initial_state[1]']
        """
        rows = []
        for r in self.records:
            row = {}
            for k, v in r.items():
                if isinstance(v, (list, tuple)) and all(
                        isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                    row.update({f"{k}[{i}]": x for i, x in enumerate(v)})
                elif isinstance(v, (list, tuple)):
                    row[k] = str(encode(v)) if any(isinstance(x, complex) for x in v) \
                        else str(v)
                else:
                    row[k] = v
            rows.append(row)
        return rows

    def to_pandas(self) -> pandas.DataFrame:
        """The records as a :class:`pandas.DataFrame`, one row per run.

        Needs pandas (the ``sweep`` extra: ``pip install "adaptive-hinf[sweep]"``).

        Returns
        -------
        pandas.DataFrame
            The rows of :meth:`rows`, indexed by ``'run'``.

        Raises
        ------
        ImportError
            If pandas is not installed.

        See Also
        --------
        SweepResult.rows : The same rows as a list of dicts.
        SweepResult.to_csv : The rows written to a CSV file, without pandas.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> res.to_pandas()["gamma"].tolist()
        [0.5, 2.0]
        """
        try:
            import pandas as pd
        except ImportError:   # pragma: no cover - pandas is in the test extra
            raise ImportError("SweepResult.to_pandas needs pandas: install the 'sweep' "
                              'extra, pip install "adaptive-hinf[sweep]"') from None
        return pd.DataFrame(self.rows()).set_index("run")

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write :meth:`rows` to a CSV file (no pandas needed).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write (replaced if it exists); one column per field
            of :meth:`rows`, a header line first.

        Returns
        -------
        pathlib.Path
            `path`.

        Raises
        ------
        ValueError
            If `path` is not a file path.

        See Also
        --------
        SweepResult.rows : The rows written.
        SweepResult.to_pandas : The rows as a data frame.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5]}, T=0.5,
        ...                     progress=False)
        >>> p = res.to_csv(pathlib.Path(tempfile.mkdtemp()) / "sweep.csv")
        >>> p.read_text().splitlines()[0].split(",")[:2]
        ['run', 'gamma']
        """
        if not isinstance(path, (str, os.PathLike)):
            raise ValueError(f"path must be a file path, got {path!r}")
        path = Path(path)
        rows = self.rows()
        names = list(dict.fromkeys(k for row in rows for k in row))
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=names)
            w.writeheader()
            w.writerows(rows)
        return path

    def summary(self, quantiles: Iterable[float] = (0.05, 0.25, 0.5, 0.75, 0.95)) -> dict:
        """Quantiles of each metric over the runs that succeeded.

        Parameters
        ----------
        quantiles : sequence of float, optional
            In [0, 1]; default 5 %, 25 %, 50 %, 75 %, 95 %.

        Returns
        -------
        dict
            ``{metric: {quantile: value}}`` for the :data:`METRICS`, and
            ``'counts'``: :meth:`counts`.

        Raises
        ------
        ValueError
            If `quantiles` is not a non-empty sequence of numbers in [0, 1].

        See Also
        --------
        SweepResult.counts : The counts of runs by outcome.
        SweepResult.column : One metric of every run, as an array.

        Examples
        --------
        >>> import adaptive_hinf as ah
        >>> res = ah.sweep.grid("cart_pendulum_case1_rho1", {"gamma": [0.5, 2.0]},
        ...                     T=0.5, progress=False)
        >>> sorted(res.summary((0.5,))["max_abs_u"])
        [0.5]
        """
        if isinstance(quantiles, (str, bytes)) or not hasattr(quantiles, "__iter__"):
            raise ValueError(f"quantiles must be a sequence of numbers in [0, 1], "
                             f"got {quantiles!r}")
        qs = bounds_array(list(quantiles), "quantiles")
        if qs.ndim != 1 or qs.size == 0 or np.any((qs < 0) | (qs > 1)):
            raise ValueError(f"quantiles must be numbers in [0, 1], got {quantiles!r}")
        ok = self.column("success").astype(bool) if self.records else np.zeros(0, bool)
        out = {}
        for m in METRICS:
            v = self.column(m)[ok] if self.records else np.zeros(0)
            out[m] = {float(q): (float(np.quantile(v, q)) if v.size else math.nan)
                      for q in qs}
        out["counts"] = self.counts()
        return out


class SweepInterrupted(RuntimeError):
    """A user's executor broke during a sweep.

    The finished runs are kept: in the file given as ``out`` and in
    ``result``; the message says how to run the rest.

    Parameters
    ----------
    message : str
        What broke, and how to run the rest (``resume=True``).
    result : SweepResult
        The runs finished before the executor broke; kept as ``result``.

    See Also
    --------
    adaptive_hinf.sweep.monte_carlo : the sweeps that raise it (``executor=``).
    adaptive_hinf.sweep.grid : the same for grids.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> issubclass(ah.sweep.SweepInterrupted, RuntimeError)
    True
    """

    def __init__(self, message: str, result: SweepResult):
        super().__init__(message)
        self.result = result


# --- the JSON-lines file and the result of its records -------------------------------

def load(path: Path, header: dict, runs: list) -> tuple[dict, bool]:
    """The records already in ``path`` (a sweep with the same header), and
    whether this call extends it (a Monte-Carlo sweep with more runs: its
    first runs are the same draws, the seeds being spawned by run index)."""
    done: dict[int, dict] = {}
    with path.open() as fh:
        lines = fh.read().splitlines()
    if not lines:
        return done, False
    try:
        first = json.loads(lines[0])
    except json.JSONDecodeError:
        raise ValueError(f"out = {str(path)!r} is not a sweep file of this toolbox") from None
    if first.get("format") != FORMAT:
        raise ValueError(f"out = {str(path)!r} is not a sweep file of this toolbox")
    extends = False
    if header.get("kind") == "monte_carlo" and isinstance(first.get("n"), int) \
            and first["n"] != header["n"]:
        if first["n"] > header["n"]:
            raise ValueError(f"out = {str(path)!r} holds a sweep of n = {first['n']} runs; "
                             f"this call asks for n = {header['n']}: resume with n >= "
                             f"{first['n']} (more runs extend it), or write to another file")
        extends = True
    for key, value in header.items():
        if key == "n" and extends:
            continue
        if key == "integrator" and key not in first and value is None:
            continue          # a file written before sweeps chose integrators
        if plain(first.get(key)) != plain(value):
            raise ValueError(
                f"out = {str(path)!r} holds another sweep: its {key} is "
                f"{first.get(key)!r}, this call's is {value!r}; resume with the same "
                "arguments, or write to another file")
    for line in lines[1:]:
        try:
            item = decode(json.loads(line))
        except json.JSONDecodeError:   # a line cut short by a crash
            continue
        i = item.get("run")
        if not isinstance(i, int) or not 0 <= i < len(runs):
            continue
        if plain(item["values"]) != plain(runs[i]):
            raise ValueError(f"out = {str(path)!r}: run {i} was made with other values "
                             f"({item['values']}) than this call draws ({runs[i]}); "
                             "were the distributions changed?")
        done[i] = item["record"]
    return done, extends


def assemble(header, scenario, factory, names, runs, done, T) -> SweepResult:
    records, errs = [], []
    ncomp = len(scenario.error_components)
    for i, values in enumerate(runs):
        rec = done.get(i)
        if rec is None:
            continue
        rec = dict(rec)
        e = rec.pop("error", None)
        errs.append(np.full((ncomp, ERROR_SAMPLES), np.nan) if e is None
                    else np.asarray(e, dtype=float))
        records.append({"run": i, **values, **rec})
    horizon = scenario.T if T is None else T
    errors = (np.stack(errs) if errs else np.zeros((0, ncomp, ERROR_SAMPLES)))
    state_units, input_unit = plant_units(scenario.system)
    error_units = None if state_units is None else tuple(
        state_units[i] if i < len(state_units) else "" for i in scenario.error_components)
    return SweepResult(kind=header["kind"], scenario=scenario.name, factory=factory,
                       parameters=tuple(names), records=records,
                       time=np.linspace(0.0, horizon, ERROR_SAMPLES), errors=errors,
                       seed=header["seed"], T=float(horizon),
                       integrator=header.get("integrator"), error_units=error_units,
                       input_unit=input_unit)
