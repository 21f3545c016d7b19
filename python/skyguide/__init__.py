"""skyguide from Python: worlds, plans, missions, laws written in Python, Monte-Carlo
sweeps, and Gymnasium environments (``skyguide.gym``).

    import skyguide
    world = skyguide.World.load("narrow_gap.ron")
    result = skyguide.Mission(world, law="rgc", seed=1).run()
    print(result["reached_goal"], result["gmae_x"], result["mission_time_s"])

Everything runs in Rust (the same code as the ``skyguide`` command line); the GIL is
released while it does.
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _skyguide as _native

__all__ = [
    "World",
    "WorldFileError",
    "SkyguideError",
    "plan",
    "Mission",
    "register_law",
    "unregister_law",
    "law",
    "laws",
    "montecarlo",
]
__version__ = _native.__version__

WorldFileError = _native.WorldFileError
SkyguideError = _native.SkyguideError


class Section(Mapping):
    """A read-only section of a world file: keys as attributes and as items."""

    def __init__(self, data: Mapping[str, Any]):
        self._data = data

    def __getattr__(self, name: str) -> Any:
        try:
            return _wrap(self._data[name])
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, key: str) -> Any:
        return _wrap(self._data[key])

    def __iter__(self):
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"Section({self._data!r})"

    def to_dict(self) -> dict:
        return json.loads(json.dumps(self._data))


def _wrap(v: Any) -> Any:
    return Section(v) if isinstance(v, dict) else v


def _merge(base: Any, changes: Any) -> Any:
    if isinstance(base, dict) and isinstance(changes, Mapping):
        out = dict(base)
        for k, v in changes.items():
            out[k] = _merge(base.get(k), v) if k in base else v
        return out
    return changes


class World:
    """A validated world file. Its sections (``mission``, ``formation``, ``control``,
    ``sim``, ...) are attributes; ``spec`` is the whole file as a dict, defaults filled in.

    ``World.load`` raises :class:`WorldFileError` (with ``path``, ``line``, ``field`` and
    ``msg`` attributes) for a file that cannot be used.
    """

    def __init__(self, native: "_native.World"):
        self._native = native
        self.spec: dict = json.loads(native.spec_json())

    @classmethod
    def load(cls, path_or_name: Union[str, os.PathLike]) -> "World":
        """Load a world by path, or by bare name looked up in ``worlds/``."""
        return cls(_native.World.load(os.fspath(path_or_name)))

    @classmethod
    def from_str(cls, text: str, path: str = "<string>.ron") -> "World":
        """Validate RON text as if it were the file ``path``."""
        return cls(_native.World.from_str(text, path))

    def with_changes(self, changes: Optional[Mapping[str, Any]] = None, **sections: Any) -> "World":
        """A copy with sections changed (nested dicts merge), validated again:
        ``world.with_changes(formation={"followers": 6})``."""
        patch = dict(changes or {})
        patch.update(sections)
        spec = _merge(self.spec, patch)
        return World(self._native.with_spec_json(json.dumps(spec)))

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def source(self) -> str:
        return self._native.source

    def obstacle_array(self) -> np.ndarray:
        """Every obstacle in the world's order (cylinders, boxes, then the random forest) as rows
        ``(is_box, x, y, a, b, yaw, height)``: a cylinder has a = b = radius; a box a, b =
        half extents."""
        rows = [
            (1.0 if kind == "box" else 0.0, x, y, a, b, yaw, h)
            for kind, x, y, a, b, yaw, h in self._native.obstacles()
        ]
        return np.array(rows, dtype=float).reshape(-1, 7)

    def formation_template(self):
        """(slots (n+1, 2) with node 0 the virtual leader, edges list) of the formation."""
        slots, edges = self._native.formation()
        return np.array(slots, dtype=float), list(edges)

    def __getattr__(self, name: str) -> Any:
        spec = self.__dict__.get("spec")
        if spec is not None and name in spec:
            return _wrap(spec[name])
        raise AttributeError(name)

    def __repr__(self) -> str:
        return f"World({self.source!r})"


def _world(world: Union[World, str, os.PathLike]) -> World:
    return world if isinstance(world, World) else World.load(world)


def plan(world: Union[World, str]) -> dict:
    """The three methods of ``skyguide plan`` (proposed, astar, theta_star) on ``world``.

    Returns a dict: ``report`` (the ``plan --json`` document as a dict), ``paths[name]``
    ((k, 2) waypoints in metres), ``trajectories[name]`` (``t``, ``xy``), the proposed
    method's ``w_ini``, ``w_opt``, ``w_fin_raw``, ``corridor`` (bool grid), ``layers``
    and ``f_u``, and the map's ``occupied``, ``f_o``, ``cell_m``, ``start`` and ``goal``.
    Grids are indexed ``[y, x]``; cell (x, y) has its centre at ((x+0.5)·cell, (y+0.5)·cell).
    """
    out = _native.plan(_world(world)._native)
    out["report"] = json.loads(out["report"])
    return out


def register_law(name: str, law: Callable) -> None:
    """Register a formation law written in Python under ``name``.

    ``law(followers, ref) -> commands`` is called at the control rate: ``followers`` is
    an (n, 2) array of the followers' measured positions, ``ref`` a dict with the
    reference (``leader``, ``velocity``, ``heading``, ``omega``, ``scale``,
    ``scale_rate``, and each follower's desired ``slots`` and ``slot_velocities`` as
    (n, 2) arrays); it returns the (n, 2) velocity commands (m/s). A class is built once
    per mission as ``law(context)``, ``context`` holding ``followers``, ``slots`` (the
    template), ``edges``, ``u_max`` and ``world``, and its instances are called.
    """
    _native.register_law(name, law)


def unregister_law(name: str) -> None:
    _native.unregister_law(name)


def law(name: str):
    """Decorator form of :func:`register_law`."""

    def deco(f):
        register_law(name, f)
        return f

    return deco


def laws() -> list:
    """Every law a mission can fly: the built-in ones, then the Python ones."""
    return _native.laws()


class Mission:
    """One mission of ``world`` flown by ``law`` (default: the world's ``control.law``)
    with ``seed`` (default: ``sim.seed``): the same mission as
    ``skyguide world WORLD --controller LAW --seed SEED``.

    ``run()`` flies it to the end and returns the result (the ``world --json`` document
    as a dict); ``step(n)`` advances n physics ticks; ``state`` gives the vehicles and the
    reference as arrays; with ``keep_samples=True``, ``timeseries()`` gives every
    control tick as a DataFrame (or a dict of arrays without pandas).
    """

    def __init__(self, world: Union[World, str], law: Optional[str] = None,
                 seed: Optional[int] = None, keep_samples: bool = False,
                 disturbed: bool = False):
        self.world = _world(world)
        self._native = _native.Mission(self.world._native, law, seed, keep_samples, disturbed)

    def run(self) -> dict:
        return json.loads(self._native.run())

    def step(self, n: int = 1) -> bool:
        """Advance ``n`` physics ticks; True while the mission goes on."""
        return self._native.step(n)

    @property
    def done(self) -> bool:
        return self._native.done

    @property
    def stop_reason(self) -> Optional[str]:
        return self._native.stop_reason

    @property
    def result(self) -> Optional[dict]:
        return json.loads(self._native.result_json()) if self._native.done else None

    @property
    def state(self) -> dict:
        """``time``, ``tick``; per member ``positions`` (true, (n, 3)), ``velocities``,
        ``measured`` ((n, 2)), ``slots`` (desired); the reference ``leader``,
        ``leader_velocity``, ``heading``, ``scale``, ``scale_rate``, ``omega``; the UGVs'
        ``ugv_positions``, ``ugv_headings``, ``ugv_speeds``; ``collisions``."""
        return self._native.state()

    def samples(self) -> dict:
        """The kept samples as arrays (``uavs``, ``measured``, ``slots``: one (T, 2) per UAV)."""
        return self._native.samples()

    def timeseries(self):
        """The kept samples, one row per control tick: ``t``, ``leader_x/y``, sizes,
        rotation, UGV clearance, ``ugv_x/y`` and per UAV ``uav{i}_x/y``, ``measured{i}_x/y``,
        ``slot{i}_x/y``. A pandas DataFrame when pandas is installed, else a dict."""
        s = self.samples()
        cols = {"t": s["t"], "after_acquisition": np.array(s["after_acquisition"], dtype=bool)}
        for k in ("leader", "ugv"):
            cols[f"{k}_x"], cols[f"{k}_y"] = s[k][:, 0], s[k][:, 1]
        for k in ("ideal_size", "actual_size", "rotation", "ugv_clearance"):
            cols[k] = s[k]
        for key, prefix in (("uavs", "uav"), ("measured", "measured"), ("slots", "slot")):
            for i, a in enumerate(s[key]):
                cols[f"{prefix}{i}_x"], cols[f"{prefix}{i}_y"] = a[:, 0], a[:, 1]
        try:
            import pandas as pd
        except ImportError:
            return cols
        return pd.DataFrame(cols)


def montecarlo(world: Union[World, str], runs: int, laws: Sequence[str] = ("rgc", "apf"),
               jobs: Optional[int] = None, seed: int = 1,
               out: Optional[Union[str, os.PathLike]] = None):
    """``skyguide montecarlo WORLD --runs RUNS --controller LAWS --seed SEED``: the same
    rows, ordered by run then law, as a DataFrame (a dict of arrays without pandas).
    ``out`` keeps ``runs.csv`` and its manifest (default: a temporary folder)."""
    w = _world(world)
    if isinstance(laws, str):
        laws = laws.split(",")
    if out is None:
        with tempfile.TemporaryDirectory() as d:
            cols = _native.montecarlo(w._native, runs, list(laws), d, jobs, seed)
    else:
        cols = _native.montecarlo(w._native, runs, list(laws), os.fspath(out), jobs, seed)
    try:
        import pandas as pd
    except ImportError:
        return cols
    return pd.DataFrame(cols)
