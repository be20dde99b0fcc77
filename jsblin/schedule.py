"""Models stacked over a sweep's grid, for gain scheduling: ``models.npz``, ``models.mat``
and :class:`ModelSchedule`.

After a sweep, :func:`write_stack` gathers every point's ``linear_model.json`` into two
files beside them:

- ``models.npz`` (numpy) and ``models.mat`` (MATLAB, scipy.io) with ``A, B, C, D``
  stacked over the points (shape ``grid + (n, n)`` and so on), ``x0, u0, y0, xdot0``,
  ``ok`` (False where the point failed: its matrices are NaN), the operating-point
  table (``op_names``, ``op_units``, ``op`` of shape ``grid + (k,)``: altitude, Mach,
  calibrated airspeed, true airspeed, flight-path angle, alpha, weight, c.g., then the
  trimmed controls), ``point_names``, the coordinates (``coordinates``, and per
  coordinate ``coord_<name>``: its values along its axis) and the names and units of the
  states, inputs and outputs.

The grid is found from the points themselves: the sweep fields that vary (``condition``,
``altitude_ft``, ``cg``, ``weight_kg``, ``mach``, ``vc_kt``, ``points``), in that order,
each an axis of its distinct values (numbers ascending); when the points are not their full
product the stack is one axis of K points.

:func:`load_sweep` reads ``models.npz`` into a :class:`ModelSchedule`, whose
:meth:`~ModelSchedule.at` gives the model at any point of the grid: multilinear
interpolation of A, B, C, D, x0, u0, y0 between the grid's corners (exact at grid
points), a named value for a text coordinate (``condition="V"``), and a one-line error
outside the grid. Pure numpy/scipy: never imports jsbsim.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from jsblin._io import write_atomic
from jsblin.errors import UsageError

__all__ = ["STACK_NPZ", "STACK_MAT", "COORDINATES", "ModelSchedule", "write_stack", "load_sweep"]

STACK_NPZ = "models.npz"
STACK_MAT = "models.mat"
STACK_SCHEMA = "jsblin.model_stack/1"

COORDINATES = (("condition", "condition_id"), ("altitude_ft", "altitude_ft"), ("cg", "cg"),
               ("weight_kg", "weight_kg"), ("mach", "mach"), ("vc_kt", "vc_kt"), ("points", "points"))
"""(coordinate name, SweepPoint field) in axis order."""

_OP = (("altitude_m", "m"), ("mach", "-"), ("vc_kt", "kt"), ("vt_m_s", "m/s"), ("gamma_deg", "deg"),
       ("alpha_deg", "deg"), ("weight_kg", "kg"), ("cg_mac", "-"))
_STACKED = ("A", "B", "C", "D", "x0", "u0", "y0", "xdot0")


def _grid(points) -> tuple[list[str], list[list], tuple[int, ...], list[tuple[int, ...]], bool]:
    """The varying coordinates, their values (per axis on a product grid, else per point),
    the grid's shape, each point's index and whether the points are a full product."""
    names, axes = [], []
    for name, attr in COORDINATES:
        values = [getattr(p, attr) for p in points]
        distinct = list(dict.fromkeys(values))
        if len(distinct) > 1:
            if all(isinstance(v, (int, float)) and v is not None for v in distinct):
                distinct = sorted(distinct)
            names.append(name)
            axes.append(distinct)
    shape = tuple(len(a) for a in axes)
    index = [tuple(a.index(getattr(p, dict(COORDINATES)[n])) for n, a in zip(names, axes)) for p in points]
    if int(np.prod(shape, dtype=np.int64)) != len(points) or len(set(index)) != len(points):
        # Not a full product: one axis of points, each coordinate per point.
        per_point = [[getattr(p, dict(COORDINATES)[n]) for p in points] for n in names]
        return names, per_point, (len(points),), [(k,) for k in range(len(points))], False
    return names, axes, shape, index, True


def write_stack(out_dir: str | os.PathLike, results) -> tuple[Path, Path] | None:
    """Write ``models.npz`` and ``models.mat`` of a finished sweep (see the module's docstring).

    Parameters
    ----------
    out_dir : path
        The sweep's directory.
    results : sequence of jsblin.sweep.SweepResult
        Every point's result, in the sweep's order (``SweepSummary.results``).

    Returns
    -------
    (Path, Path) or None
        The files written; None when no point has a model (nothing to stack) or the
        points' models do not share states, inputs and outputs (then no stack is written
        and any earlier one is removed, so that a stale stack never describes other points).
    """
    from jsblin.linear import model_from_dict

    out = Path(out_dir)
    models = {}
    for r in results:
        if r.status == "ok":
            with open(r.path, encoding="utf-8") as fh:
                models[r.point.name] = model_from_dict(json.load(fh), source=r.path)
    stale = [out / STACK_NPZ, out / STACK_MAT]
    first = next(iter(models.values()), None)
    same = first is not None and all(
        (m.states, m.inputs, m.outputs) == (first.states, first.inputs, first.outputs) for m in models.values())
    if not same:
        for path in stale:
            if path.exists():
                path.unlink()
        return None
    points = [r.point for r in results]
    names, axes, shape, index, product = _grid(points)
    n, m, k = len(first.states), len(first.inputs), len(first.outputs)
    controls = list((first.provenance.get("controls_u0") or {}).keys())
    sizes = {"A": (n, n), "B": (n, m), "C": (k, n), "D": (k, m), "x0": (n,), "u0": (m,), "y0": (k,), "xdot0": (n,)}
    stack = {key: np.full(shape + s, np.nan) for key, s in sizes.items()}
    op_names = [name for name, _ in _OP] + [f"control_{c}" for c in controls]
    op_units = [unit for _, unit in _OP] + [first.trim.get("control_units", {}).get(c, "") for c in controls]
    op = np.full(shape + (len(op_names),), np.nan)
    ok = np.zeros(shape, dtype=bool)
    point_names = np.empty(shape, dtype=object)
    for p, idx in zip(points, index):
        point_names[idx] = p.name
        model = models.get(p.name)
        if model is None:
            continue
        ok[idx] = True
        for key in _STACKED:
            stack[key][idx] = np.asarray(getattr(model, key), dtype=float)
        achieved = (model.condition.get("achieved") or {})
        values = [achieved.get("altitude_m"), achieved.get("mach"), achieved.get("vc_kt"), achieved.get("vt_m_s"),
                  achieved.get("gamma_deg"), achieved.get("alpha_deg"), achieved.get("weight_kg"),
                  achieved.get("cg_mac")]
        values += [(model.provenance.get("controls_u0") or {}).get(c) for c in controls]
        op[idx] = [math.nan if v is None else float(v) for v in values]
    coords = {}
    for name, values in zip(names, axes):
        numeric = all(isinstance(v, (int, float)) for v in values)
        coords[f"coord_{name}"] = np.array(values, dtype=float) if numeric else np.array([str(v) for v in values])
    meta = {"schema": STACK_SCHEMA, "aircraft": first.aircraft, "axes": first.axes,
            "grid": "product" if product else "points"}
    arrays: dict[str, Any] = dict(stack)
    arrays.update(ok=ok, op=op, **coords)
    text = {"states": first.states, "state_units": first.state_units, "inputs": first.inputs,
            "input_units": first.input_units, "outputs": first.outputs, "output_units": first.output_units,
            "op_names": op_names, "op_units": op_units, "coordinates": names}

    def _npz(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays, **{key: np.array([str(s) for s in v], dtype=str) for key, v in text.items()},
                     point_names=np.array(point_names.astype(str), dtype=str), metadata=np.array(json.dumps(meta)))

    def _mat(tmp: str) -> None:
        import scipy.io

        from jsblin.linear import _cell

        mdict: dict[str, Any] = dict(arrays)
        mdict["ok"] = ok.astype(float)
        for key, v in text.items():
            mdict[key] = _cell([str(s) for s in v])
        mdict["point_names"] = _cell([str(s) for s in point_names.ravel()])
        mdict["grid_shape"] = np.array(shape, dtype=float).reshape(1, -1)
        mdict["metadata_json"] = json.dumps(meta)
        with open(tmp, "wb") as fh:
            scipy.io.savemat(fh, mdict, format="5", do_compression=True, oned_as="row")

    return write_atomic(out / STACK_NPZ, _npz), write_atomic(out / STACK_MAT, _mat)


@dataclass(frozen=True, eq=False)
class ModelSchedule:
    """Linear models over a sweep's grid (``models.npz``; :func:`load_sweep`).

    Attributes
    ----------
    aircraft, axes : str
    coordinates : tuple of str
        The grid's axes, named as the sweep's (``altitude_ft``, ``mach``, ``condition``...).
    values : dict of str to tuple
        Each coordinate's values along its axis (numbers ascending).
    shape : tuple of int
        The grid's shape (``(K,)`` when the points are not a full product).
    A, B, C, D, x0, u0, y0, xdot0 : ndarray
        Stacked: ``shape + (n, n)`` and so on; NaN at a failed point.
    ok : ndarray of bool, shape ``shape``
    op, op_names, op_units : the operating-point table (``shape + (k,)``)
    point_names : ndarray of str, shape ``shape``
    states, state_units, inputs, input_units, outputs, output_units : tuple of str
    """

    aircraft: str
    axes: str
    coordinates: tuple[str, ...]
    values: dict[str, tuple]
    shape: tuple[int, ...]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    xdot0: np.ndarray
    ok: np.ndarray
    op: np.ndarray
    op_names: tuple[str, ...]
    op_units: tuple[str, ...]
    point_names: np.ndarray
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    inputs: tuple[str, ...]
    input_units: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    product: bool = field(default=True)

    def __repr__(self) -> str:
        grid = " x ".join(f"{c} ({len(set(self.values[c]))})" for c in self.coordinates) or "one point"
        return (f"ModelSchedule({self.aircraft}, {self.axes} axes: {grid}, {int(self.ok.sum())} of {self.ok.size} "
                f"points with a model; {len(self.states)} states, {len(self.inputs)} inputs, "
                f"{len(self.outputs)} outputs)")

    __str__ = __repr__

    def _model(self, arrays: dict[str, np.ndarray], label: str, where: dict[str, Any]):
        from jsblin.linear import LinearModel

        n, m = len(self.states), len(self.inputs)
        return LinearModel(
            aircraft=self.aircraft, states=self.states, state_units=self.state_units, inputs=self.inputs,
            input_units=self.input_units, x0=arrays["x0"], u0=arrays["u0"], xdot0=arrays["xdot0"],
            A=arrays["A"], B=arrays["B"], A_error=np.full((n, n), np.nan), B_error=np.full((n, m), np.nan),
            axes=self.axes, condition={"schedule": dict(where)}, provenance={"schedule": label},
            outputs=self.outputs, output_units=self.output_units, C=arrays["C"], D=arrays["D"], y0=arrays["y0"])

    @property
    def models(self) -> np.ndarray:
        """Every grid point's :class:`~jsblin.linear.LinearModel` (None where it failed), an
        object array of the grid's shape."""
        out = np.empty(self.shape, dtype=object)
        for idx in np.ndindex(*self.shape):
            if self.ok[idx]:
                where = {c: self._value_at(c, idx) for c in self.coordinates}
                out[idx] = self._model({k: getattr(self, k)[idx] for k in _STACKED}, str(self.point_names[idx]), where)
        return out

    def _value_at(self, name: str, idx: tuple[int, ...]):
        k = self.coordinates.index(name)
        values = self.values[name]
        return values[idx[k]] if self.product else values[idx[0]]

    def to_control(self) -> np.ndarray:
        """Every grid point's python-control ``StateSpace`` (:meth:`LinearModel.to_control`), an
        object array of the grid's shape (None where the point failed)."""
        out = np.empty(self.shape, dtype=object)
        for idx, model in np.ndenumerate(self.models):
            out[idx] = None if model is None else model.to_control()
        return out

    def at(self, **coordinates):
        """The model at a point of the grid: multilinear interpolation between the corners of
        its cell (exact at a grid point).

        Parameters
        ----------
        **coordinates
            One value per coordinate of the grid (``altitude_ft=12500, mach=0.65``); a text
            coordinate (``condition``, ``cg``) takes one of its values.

        Returns
        -------
        LinearModel
            Interpolated A, B, C, D, x0, u0, y0 (error estimates NaN).

        Raises
        ------
        UsageError
            A coordinate missing or unknown, a value outside the grid (no extrapolation), a
            text value not in the grid, or a failed point among the corners.
        """
        unknown = sorted(set(coordinates) - set(self.coordinates))
        if unknown:
            raise UsageError(f"unknown coordinate {unknown[0]!r}; this schedule's are: {', '.join(self.coordinates)}")
        missing = [c for c in self.coordinates if c not in coordinates]
        if missing:
            raise UsageError(f"give every coordinate of the schedule: {', '.join(missing)} missing")
        if not self.product:
            return self._at_point(coordinates)
        corners: list[list[tuple[int, float]]] = []
        for name in self.coordinates:
            values, want = self.values[name], coordinates[name]
            if not all(isinstance(v, (int, float)) for v in values):
                if str(want) not in [str(v) for v in values]:
                    raise UsageError(f"{name} {want!r} is not in the schedule ({', '.join(map(str, values))})")
                corners.append([([str(v) for v in values].index(str(want)), 1.0)])
                continue
            x = float(want)
            lo, hi = float(values[0]), float(values[-1])
            if not (lo <= x <= hi):
                raise UsageError(f"{name} {x:g} is outside the schedule's {lo:g} to {hi:g}: it does not extrapolate")
            j = int(np.searchsorted(values, x, side="right")) - 1
            j = min(j, len(values) - 1)
            if values[j] == x:
                corners.append([(j, 1.0)])
            else:
                t = (x - float(values[j])) / (float(values[j + 1]) - float(values[j]))
                corners.append([(j, 1.0 - t), (j + 1, t)])
        result = {key: 0.0 for key in _STACKED}
        for combo in np.ndindex(*[len(c) for c in corners]):
            idx = tuple(corners[a][b][0] for a, b in enumerate(combo))
            weight = float(np.prod([corners[a][b][1] for a, b in enumerate(combo)]))
            if not self.ok[idx]:
                raise UsageError(f"point {self.point_names[idx]} of the schedule failed: no model to interpolate from")
            for key in _STACKED:
                result[key] = result[key] + weight * getattr(self, key)[idx]
        return self._model(result, "interpolated", coordinates)

    def _at_point(self, coordinates):
        for k in range(self.shape[0]):
            if all(str(self.values[c][k]) == str(coordinates[c]) for c in self.coordinates):
                if not self.ok[k]:
                    raise UsageError(f"point {self.point_names[k]} of the schedule failed: no model there")
                return self._model({key: getattr(self, key)[k] for key in _STACKED}, str(self.point_names[k]),
                                   coordinates)
        raise UsageError("these points are not a grid (not every combination was swept): at() gives the swept "
                         f"points only, and {coordinates} is not one of them")


def load_sweep(out_dir: str | os.PathLike) -> ModelSchedule:
    """The :class:`ModelSchedule` of a sweep directory (its ``models.npz``).

    Raises
    ------
    UsageError
        No ``models.npz`` there (the sweep is not finished, or ran before stacking
        existed: run it again to resume, which writes it), or not a jsblin stack.
    """
    path = Path(out_dir) / STACK_NPZ
    if not path.is_file():
        raise UsageError(f"{path}: no stacked models (the sweep is unfinished or older: rerun it to write them)")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {key: z[key] for key in z.files}
    except (OSError, ValueError) as exc:
        raise UsageError(f"{path}: cannot read as NPZ ({type(exc).__name__}: {exc})") from None
    meta = json.loads(str(data.get("metadata", "{}")))
    if meta.get("schema") != STACK_SCHEMA:
        raise UsageError(f"{path}: not a jsblin model stack (schema {meta.get('schema')!r})")
    names = tuple(str(s) for s in data["coordinates"].tolist())
    values = {}
    for name in names:
        raw = data[f"coord_{name}"]
        values[name] = tuple(raw.tolist()) if raw.dtype.kind == "f" else tuple(str(s) for s in raw.tolist())
    product = meta.get("grid") == "product"
    text = {key: tuple(str(s) for s in data[key].tolist()) for key in
            ("states", "state_units", "inputs", "input_units", "outputs", "output_units", "op_names", "op_units")}
    return ModelSchedule(aircraft=meta["aircraft"], axes=meta["axes"], coordinates=names, values=values,
                         shape=tuple(data["ok"].shape), ok=data["ok"], op=data["op"],
                         point_names=data["point_names"], product=product,
                         **{key: data[key] for key in _STACKED}, **text)


