"""Page links in Python: the corpus of tests/node/link.mjs (the page's own links, older
forms, the malformed links of the page's tests, mutations) decodes to what the page's
codec decodes, or is refused with its message, and is written back the same."""

import json
import pathlib
import subprocess
import tempfile

import pytest

import options_playground as op
from options_playground import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def corpus(cli):
    import os
    binary = os.environ.get("OPTIONS_PLAYGROUND_BIN", str(ROOT / "target/release/options-playground"))
    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "corpus.json"
        subprocess.run(["node", str(ROOT / "tests/node/link.mjs"), binary, "--write", str(out)], check=True, cwd=ROOT)
        return json.loads(out.read_text())


def test_the_link_corpus_decodes_as_the_page_decodes_it(corpus):
    links, expected = corpus["corpus"], corpus["expected"]
    assert len(links) > 3000
    opened = refused = 0
    for f, want in zip(links, expected):
        try:
            text = _core.link_decode(f, url=False)
            got = {"state": None} if text is None else {"state": json.loads(text)}
        except _core.LinkError as e:
            got = {"error": str(e)}
        if "link" in want:
            got["link"] = _core.link_encode(json.dumps(got["state"]))
        assert got == want, f
        opened += "state" in want and want["state"] is not None
        refused += "error" in want
    assert opened > 500 and refused > 2000


def test_a_world_opens_from_a_whole_url_and_writes_its_link_back(corpus):
    for f, want in zip(corpus["corpus"], corpus["expected"]):
        if want.get("state") and not f.startswith("#"):
            w = op.World.from_link("https://example.org/options-playground/?x=1#" + f)
            assert w.to_link() == "#" + want["link"]
            assert op.World(w.state) == w
            assert w.map == want["state"]["map"]
            break
    else:
        pytest.fail("no opened link in the corpus")


def test_a_links_experiment_is_the_page_request_and_runs(cli):
    g = "g=13.13.ASgMAQwEDAEMBB4EDAEMBAwBDAcACgwEDAcACgwBDAQMAQwEHgQMAQwo&d=1.1&h=3.6_6.2_7.9_10.6"
    w = op.World.from_link(f"#v1&{g}&s=99&tr=3&te=40&ts=A,A+H,L shown")
    code, out, err = cli("link", "decode", f"https://x/#v1&{g}&s=99&tr=3&te=40&ts=A,A+H,L shown")
    assert code == 0, err
    doc = json.loads(out)
    req = w.requests()
    assert req["experiment"] == doc["requests"]["experiment"]
    assert req["experiment"]["seed"] == 99 and req["experiment"]["repetitions"] == 3
    shown = req["experiment"]["sets"][2]
    assert shown["name"] == "L shown" and shown["subgoals"] == op.run("learn-options", req["learn-options"])["chosen"]
    assert op.dumps(op.run("experiment", req["experiment"])) + "\n" == cli("experiment", input_text=json.dumps(req["experiment"]))[1]


def test_a_request_becomes_a_link_that_holds_it(cli):
    req = {"preset": "four-rooms-wall", "destination": [3, 6], "sets": ["A", "H", "A+H"], "repetitions": 3, "seed": 11,
           "agent": {"episodes": 100, "cap": 1000, "alpha": 0.25}, "dynamics": {"gamma": 0.9}}
    w = op.World.from_request(req)
    code, out, err = cli("link", "encode", "-", input_text=json.dumps(req))
    assert code == 0, err
    assert out.strip() == w.to_link()
    back = op.World.from_link(w.to_link())
    assert back.params["alpha"] == 0.25 and back.params["gamma"] == 0.9 and back.params["cap"] == 1000
    assert back.destination == (3, 6) and back.subgoals == [(3, 6), (6, 2), (7, 9), (10, 6)]
    # What a link cannot carry is refused, naming the key.
    with pytest.raises(op.Error) as e:
        op.World.from_request({**req, "plan": {"tolerance": 1e-3}})
    assert e.value.place == "plan.tolerance"
