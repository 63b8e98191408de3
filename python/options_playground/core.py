"""The core's stages from Python: `run` (a request dict in, the result dict out, the same
bytes as the command line once written by `dumps`), and typed conveniences whose array
results are numpy arrays."""

from __future__ import annotations

import json
import math
import re
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Mapping

import numpy as np

from . import _core


class Error(ValueError):
    """A request the core refuses. `message` is the core's text; `place` the place in the
    request it names (`agent.cap`, `demonstrations[2].states[5]`), or None."""

    def __init__(self, message: str, place: str | None = None):
        super().__init__(message)
        self.message = message
        self.place = place if place is not None else _place_of(message)


class LinkError(Error):
    """A link the page would refuse, with the page's message."""


_PLACE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*|\[\d+\])*): ")
_PARAM = re.compile(r"^parameter ([A-Za-z_][\w.]*(?:\[\d+\])?) = ")
_UNKNOWN = re.compile(r'^unknown key "([^"]+)"')


def _place_of(message: str) -> str | None:
    for pattern in (_PLACE, _PARAM, _UNKNOWN):
        m = pattern.match(message)
        if m:
            return m.group(1)
    return None


def _plain(value: Any, place: str = "") -> Any:
    """`value` with numpy scalars and arrays as Python numbers and lists; refuses what
    JSON cannot hold (NaN, infinities, other types) naming the place."""
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise Error(f"{place or 'request'}: key {k!r} is not text; request keys are strings", place or None)
            out[k] = _plain(v, f"{place}.{k}" if place else k)
        return out
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{place}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise Error(f"{place or 'request'}: {value} is not a number the core reads (JSON has no NaN or infinity)", place or None)
        return value
    raise Error(f"{place or 'request'}: a {type(value).__name__} cannot be sent to the core; use numbers, text, lists and dicts", place or None)


def _text(request: Any) -> str:
    if isinstance(request, str):
        return request
    if not isinstance(request, Mapping):
        raise TypeError(f"a request is a dict (or its JSON text), not a {type(request).__name__}")
    return json.dumps(_plain(request), allow_nan=False)


# The core functions that read a page link: their bad text is a LinkError.
_LINK_FUNCTIONS = ("link_decode",)


def _call(fn, *args):
    # Text with a lone surrogate (\ud800 alone) is no Unicode the core can take: say so
    # here, naming where, rather than let PyO3 raise UnicodeEncodeError.
    for a in args:
        if isinstance(a, str):
            try:
                a.encode("utf-8")
            except UnicodeEncodeError as e:
                kind = LinkError if getattr(fn, "__name__", "") in _LINK_FUNCTIONS else Error
                raise kind(
                    f"the text holds a lone surrogate {a[e.start]!r} at character {e.start}: it is not Unicode text (a surrogate must come in a pair)"
                ) from None
    try:
        return fn(*args)
    except _core.LinkError as e:
        raise LinkError(str(e)) from None
    except _core.CoreError as e:
        raise Error(str(e)) from None


def run(stage: str, request: Mapping[str, Any] | str | None = None) -> dict:
    """Runs a stage (`plan`, `demos`, `learn-options`, `experiment`, … every one of
    `STAGES`) on a request and returns its result. The work runs without the GIL; a
    request's `threads` works as on the command line. Raises `Error` on bad input."""
    if not isinstance(stage, str):
        raise TypeError(f"stage is a name like 'plan', not a {type(stage).__name__}")
    return json.loads(_call(_core.run, stage, _text({} if request is None else request)))


def dumps(result: Any) -> str:
    """A result (or any JSON value) written as the command line writes it: keys sorted,
    floats in their shortest round-trip form, no spaces. `dumps(run(s, r))` is the
    command line's output for `r`, byte for byte (less its final newline)."""
    return _call(_core.canonical, json.dumps(_plain(result), allow_nan=False))


def _world(request: Mapping[str, Any]) -> dict:
    """The grid of a request: width, height and the cell of each state."""
    m = run("mdp", {k: request[k] for k in ("preset", "map", "size", "maze_seed", "destination", "dynamics", "subgoals") if k in request})
    return {"width": m["width"], "height": m["height"], "cells": [(s["row"], s["col"]) for s in m["states"]]}


def _grid(values, cells, height, width, fill, dtype):
    out = np.full((height, width), fill, dtype=dtype)
    for (r, c), v in zip(cells, values):
        out[r, c] = fill if v is None else v
    return out


def plan(request: Mapping[str, Any]) -> dict:
    """The `plan` stage, with `values` (rows × cols, NaN on walls), `policy_grid`
    (rows × cols, −1 on walls) and `v`, `q`, `policy` as numpy arrays."""
    r = run("plan", request)
    w = _world(request)
    r["v"] = np.array(r["v"], dtype=float)
    r["q"] = np.array(r["q"], dtype=float)
    r["policy"] = np.array(r["policy"], dtype=np.int64)
    r["values"] = _grid(r["v"], r["cells"], w["height"], w["width"], np.nan, float)
    r["policy_grid"] = _grid(r["policy"], r["cells"], w["height"], w["width"], -1, np.int64)
    return r


def _demo_arrays(demos):
    for d in demos:
        for k in ("states", "actions"):
            if k in d:
                d[k] = np.array(d[k], dtype=np.int64)
        if "cells" in d:
            d["cells"] = np.array(d["cells"], dtype=np.int64).reshape(-1, 2)
    return demos


def demos(request: Mapping[str, Any]) -> dict:
    """The `demos` stage; each demonstration's `states`, `actions` and `cells` as arrays."""
    r = run("demos", request)
    _demo_arrays(r.get("demonstrations", []))
    return r


def _policies(options):
    for group in options.values() if isinstance(options, dict) else [options]:
        for o in group:
            if "policy" in o:
                o["policy"] = np.array(o["policy"], dtype=np.uint8)
    return options


def learn_options(request: Mapping[str, Any]) -> dict:
    """The `learn-options` stage; `distances` as a matrix, each option's `policy` as a
    rows × cols array (255 where it takes no action), demonstrations as arrays. The
    options become Python objects with `options_from(result, set)`."""
    r = run("learn-options", request)
    r["distances"] = np.array(r["distances"], dtype=float).reshape(len(r["distances"]), -1)
    _demo_arrays(r.get("demonstrations", []))
    _policies(r.get("options", {}))
    return r


def discover(request: Mapping[str, Any]) -> dict:
    """The `discover` stage; `scores` as an array of [row, col, score] rows."""
    r = run("discover", request)
    if r.get("scores") is not None:
        r["scores"] = np.array(r["scores"], dtype=float).reshape(len(r["scores"]), -1)
    return r


def experiment(request: Mapping[str, Any]) -> dict:
    """The `experiment` stage; each set's `mean`, `smoothed` and `stderr` learning
    curves (steps per episode) as arrays of one value an episode."""
    r = run("experiment", request)
    for s in r["sets"]:
        for k in ("mean", "smoothed", "stderr"):
            s[k] = np.array(s[k], dtype=float)
    return r


def learning_curves(request: Mapping[str, Any], workers: int = 1) -> dict[str, np.ndarray]:
    """Steps per episode of every run of an experiment, by set: runs × episodes int
    arrays. Each run is an `experiment-slice` of one repetition (the same runs as
    `experiment`'s, which averages them); `workers` run at once (the core releases the
    GIL)."""
    req = _plain(dict(request))
    reps = req.get("repetitions", 20)
    if not isinstance(reps, int) or isinstance(reps, bool):
        raise Error(f"repetitions: {reps!r} is not a whole number", "repetitions")

    def one(i):
        return run("experiment-slice", {**req, "reps": [i, i + 1]})

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        slices = list(pool.map(one, range(reps)))
    names = [s["name"] for s in slices[0]["sets"]] if slices else []
    return {n: np.array([sl["sets"][k]["steps"] for sl in slices], dtype=np.int64) for k, n in enumerate(names)}


def policy_value(request: Mapping[str, Any], policy) -> np.ndarray:
    """The exact value of a fixed policy (one action 0..3, N S E W, per state) in a
    request's world: V^π from a dense linear solve (the core's src/plan/evaluate.rs)."""
    pol = [int(a) for a in np.asarray(policy).reshape(-1)]
    return np.array(_call(_core.policy_value, _text(request), pol), dtype=float)
