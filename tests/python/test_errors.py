"""Bad input from Python gets a clear exception naming the place, and nothing panics
across the boundary: wrong types, NaN and infinities, bad links, and thousands of
mutated requests."""

import json
import math
import random

import numpy as np
import pytest

import options_playground as op
from options_playground import _core


def test_wrong_types_raise_clear_exceptions():
    with pytest.raises(TypeError, match="stage is a name"):
        op.run(3, {})
    with pytest.raises(TypeError, match="a request is a dict"):
        op.run("plan", [1, 2])
    with pytest.raises(op.Error) as e:
        op.run("plan", {"preset": "four-rooms-pond", "seed": {1, 2}})
    assert e.value.place == "seed" and "set cannot be sent" in e.value.message
    with pytest.raises(op.Error) as e:
        op.run("train", {"preset": "four-rooms-wall", "set": "A", "agent": {"cap": "many"}})
    assert e.value.place == "agent.cap"
    with pytest.raises(op.Error, match="unknown stage"):
        op.run("plam", {})
    with pytest.raises(op.Error) as e:
        op.run("plan", {"preset": "four-rooms-pond", "colour": 1})
    assert e.value.place == "colour"
    # numpy values are numbers.
    assert op.run("plan", {"preset": "four-rooms-pond", "seed": np.int64(3), "dynamics": {"gamma": np.float32(0.5)}})["converged"]


def test_nan_and_infinities_are_refused_with_their_place():
    for bad in (math.nan, math.inf, -math.inf, np.nan):
        with pytest.raises(op.Error) as e:
            op.run("plan", {"preset": "four-rooms-pond", "dynamics": {"rewards": {"pond": bad}}})
        assert e.value.place == "dynamics.rewards.pond" and "NaN or infinity" in e.value.message
        with pytest.raises(op.Error):
            op.dumps({"x": [1, bad]})
    with pytest.raises(op.Error, match="malformed JSON"):
        op.run("plan", '{"preset": NaN}')


def test_bad_links_raise_the_pages_message():
    with pytest.raises(op.LinkError, match="not an Options Playground link"):
        op.World.from_link("https://example.org/#hello")
    with pytest.raises(op.LinkError, match=r"P\(intended move\) must be a number from 0 to 1 \(it is 1.5\)"):
        op.World.from_link("#v1&g=3.2.AQ8&d=0.0&p=1.5")
    with pytest.raises(op.Error, match="fragment is empty"):
        op.World.from_link("https://example.org/#")
    with pytest.raises(TypeError):
        op.World.from_link(None)
    with pytest.raises(op.LinkError, match="unknown parameter"):
        op.World({"map": ["G.", ".."], "params": {"colour": 1}})
    with pytest.raises(op.LinkError, match="Runs must be"):
        op.World.from_ascii("G..\n...").replace(repetitions=0)
    with pytest.raises(op.Error):
        op.GridEnv({"map": ["G#.", "##."]}).step(0)


def test_nothing_panics_across_the_boundary(cross_requests):
    rng = random.Random(5)
    junk = [None, -1, 2 ** 70, 1e308, -0.0, "", "x" * 300, [], {}, [[]], True, {"a": {"b": [1, "2"]}}, 0.5]
    calls = 0
    for _ in range(1500):
        case = rng.choice(cross_requests)
        req = json.loads(json.dumps(case["request"]))
        # Mutate one key, or its inner key, to something odd.
        keys = list(req)
        k = rng.choice(keys + ["seed", "agent", "map", "demonstrations"])
        if isinstance(req.get(k), dict) and req[k] and rng.random() < 0.5:
            inner = rng.choice(list(req[k]))
            req[k][inner] = rng.choice(junk)
        else:
            req[k] = rng.choice(junk)
        if "repetitions" in req and isinstance(req["repetitions"], int):
            req["repetitions"] = min(req["repetitions"], 3)
        stage = case["stage"] if rng.random() < 0.9 else rng.choice(op.STAGES)
        if stage == "paper":
            continue
        try:
            op.run(stage, req)
        except op.Error:
            pass
        except BaseException as e:  # a PanicException is a BaseException
            pytest.fail(f"{stage} {json.dumps(req)[:200]}: {type(e).__name__}: {e}")
        calls += 1
    assert calls > 1000
    for text in ["#v1&g=2.2.\u0000", "#" + "%" * 40000, "#v1&" + "&".join(["s=1"] * 9000), "#v1&g=128.128." + "_" * 20000]:
        try:
            _core.link_decode(text)
        except _core.LinkError:
            pass
        except BaseException as e:
            pytest.fail(f"{text[:40]!r}: {type(e).__name__}")


def test_a_lone_surrogate_is_a_clear_error_not_a_unicode_error():
    # Python text may hold a lone surrogate; Rust text cannot. Each entry point says so.
    with pytest.raises(op.LinkError, match=r"lone surrogate '\\ud800' at character 4"):
        op.World.from_link("#v1&\ud800")
    with pytest.raises(op.Error, match="lone surrogate"):
        op.run("plan", '{"seed": "\ud800"}')
    # Inside a dict it is sent escaped, and the core's JSON reader refuses it by name.
    with pytest.raises(op.Error):
        op.run("plan", {"preset": "\ud800"})

