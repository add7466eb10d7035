"""Every argument of every public function of ``vbic_demo``, given what it cannot use: one ``VbicError``,
one line naming the argument (or the preset key), and nothing else escapes (no TypeError, ValueError,
OverflowError, OSError from underneath).

Two tables: ``BAD_CALLS``, each a value that must be refused and the error class and name expected;
``ARGUMENTS``, each argument given every value of ``ODD`` (wrong types, non-finite and huge numbers,
empty and long strings, containers, arbitrary objects): refused as above, or accepted as valid.
"""

import math

import numpy as np
import pytest

import vbic_demo as vb

SHORT = 0.02  # s: a run long enough to have rows, short enough to make accepting a value cheap


def one_line(err: BaseException) -> str:
    text = str(err)
    assert text and "\n" not in text and "Traceback" not in text, repr(text)
    return text


@pytest.fixture(scope="module")
def runs():
    return vb.simulate("fig9", duration=SHORT)


BAD_CALLS = [
    # load(preset, set): the preset
    (lambda: vb.load("no_such_preset"), vb.PresetError, "no_such_preset"),
    (lambda: vb.load(""), vb.PresetError, "no such preset"),
    (lambda: vb.load(42), vb.UsageError, "preset"),
    (lambda: vb.load(None), vb.UsageError, "preset"),
    (lambda: vb.load(b"fig9"), vb.UsageError, "preset"),
    (lambda: vb.load("x" * 5000), vb.PresetError, "xxxx"),
    # set: its shape, its keys, its values
    (lambda: vb.load("fig9", set=[("virtual.K", 1)]), vb.UsageError, "set"),
    (lambda: vb.load("fig9", set="virtual.K=[1,1]"), vb.UsageError, "set"),
    (lambda: vb.load("fig9", set={3: 1}), vb.UsageError, "set"),
    (lambda: vb.load("fig9", set={"": 1}), vb.UsageError, "set"),
    (lambda: vb.load("fig9", set={"virtual.Q": 1}), vb.PresetError, "virtual.Q"),
    (lambda: vb.load("fig9", set={"virtual.K.x": 1}), vb.PresetError, "virtual.K.x"),
    (lambda: vb.load("fig9", set={"virtual": 5}), vb.PresetError, "virtual"),
    (lambda: vb.load("fig9", set={"virtual.K": "abc"}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": None}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": {1, 2}}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": [math.nan, 1.0]}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": np.array([1.0, np.inf])}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": [10**400, 1]}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": [1.0, 2.0, 3.0]}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.K": [1.0] * 10**5}), vb.PresetError, "virtual.K"),
    (lambda: vb.load("fig9", set={"virtual.r": -0.1}), vb.PresetError, "virtual.r"),
    (lambda: vb.load("fig9", set={"virtual.r": 1j}), vb.PresetError, "virtual.r"),
    (lambda: vb.load("fig9", set={"virtual.r": "0.2"}), vb.PresetError, "virtual.r"),
    (lambda: vb.load("fig9", set={"object.motion": "teleport"}), vb.PresetError, "object.motion"),
    (lambda: vb.load("fig9", set={"title": 5}), vb.PresetError, "title"),
    # simulate(preset, *, set, duration, case)
    (lambda: vb.simulate("fig9", duration=True), vb.UsageError, "duration"),
    (lambda: vb.simulate("fig9", duration="5"), vb.UsageError, "duration"),
    (lambda: vb.simulate("fig9", duration=[1.0]), vb.UsageError, "duration"),
    (lambda: vb.simulate("fig9", duration=1j), vb.UsageError, "duration"),
    (lambda: vb.simulate("fig9", duration=-1.0), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", duration=0), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", duration=1e9), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", duration=10**400), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", duration=math.inf), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", duration=np.float64("nan")), vb.PresetError, "duration"),
    (lambda: vb.simulate("fig9", case="B_o = 7 N s/m"), vb.CaseError, "B_o = 7 N s/m"),
    (lambda: vb.simulate("fig9", case=""), vb.CaseError, "case"),
    (lambda: vb.simulate("fig9", case=3), vb.CaseError, "3"),
    (lambda: vb.simulate("fig9", case=np.int64(7)), vb.CaseError, "7"),
    (lambda: vb.simulate("fig9", case=1.5), vb.CaseError, "case"),
    (lambda: vb.simulate("fig9", case=True), vb.CaseError, "case"),
    (lambda: vb.simulate("fig9", case=[0]), vb.CaseError, "case"),
    # analysis(preset, case, *, set)
    (lambda: vb.analysis("fig9", case="nope"), vb.CaseError, "nope"),
    (lambda: vb.analysis("fig9", case=-4), vb.CaseError, "-4"),
    (lambda: vb.analysis("fig9", case=None), vb.CaseError, "case"),
    (lambda: vb.analysis(3.5), vb.UsageError, "preset"),
    (lambda: vb.analysis("fig9", set={"endpoint.M": [0, 0]}), vb.PresetError, "endpoint.M"),
    # figure(preset, *, set, analytic)
    (lambda: vb.figure(42), vb.UsageError, "preset"),
    (lambda: vb.figure(None), vb.UsageError, "preset"),
    (lambda: vb.figure("fig9", set={"virtual.Q": 1}), vb.PresetError, "virtual.Q"),
    (lambda: vb.figure("fig9", analytic="yes"), vb.UsageError, "analytic"),
    (lambda: vb.figure("fig9", analytic=None), vb.UsageError, "analytic"),
    # serve(preset, port, *, host, shared): refused before any process starts
    (lambda: vb.serve("no_such_preset", port=0), vb.PresetError, "no_such_preset"),
    (lambda: vb.serve(None, port=0), vb.UsageError, "preset"),
    (lambda: vb.serve(vb.load("fig9", set={"virtual.r": 0.2}), port=0), vb.UsageError, "set="),
    (lambda: vb.serve("presets/fig9.toml", port=0), vb.VbicError, "presets/fig9.toml"),
    (lambda: vb.serve("fig4", port=-1), vb.UsageError, "port"),
    (lambda: vb.serve("fig4", port=65536), vb.UsageError, "port"),
    (lambda: vb.serve("fig4", port="80"), vb.UsageError, "port"),
    (lambda: vb.serve("fig4", port=80.0), vb.UsageError, "port"),
    (lambda: vb.serve("fig4", port=0, host=5), vb.UsageError, "host"),
    (lambda: vb.serve("fig4", port=0, host=None), vb.UsageError, "host"),
    (lambda: vb.serve("fig4", port=0, host="not a host!"), vb.UsageError, "host"),
    (lambda: vb.serve("fig4", port=0, host="192.0.2.1"), vb.UsageError, "host"),  # TEST-NET: not this machine's
    (lambda: vb.serve("fig4", port=0, shared="no"), vb.UsageError, "shared"),
    (lambda: vb.serve("fig4", port=0, shared=1), vb.UsageError, "shared"),
]


@pytest.mark.parametrize("call,error,named", BAD_CALLS, ids=[f"{e.__name__}-{n[:20]}" for _, e, n in BAD_CALLS])
def test_bad_input_is_one_vbic_error_naming_it(call, error, named):
    with pytest.raises(error) as caught:
        call()
    assert isinstance(caught.value, vb.VbicError)
    assert named in one_line(caught.value)


def test_bad_input_to_runs_and_their_columns(runs, tmp_path):
    r = runs[0]
    for name, named in [("fo_q", "'fo_q'"), (5, "5"), (None, "None"), (["x"], "a list"), (np.ones(3), "a ndarray")]:
        with pytest.raises(vb.ColumnError) as caught:
            r[name]
        assert named in one_line(caught.value) and "fo_x" in str(caught.value)  # names it, lists the columns
    for key in ("B_o = 7 N s/m", 3, -4, 10**400):
        with pytest.raises(vb.CaseError) as caught:
            runs[key]
        assert str(key)[:20] in one_line(caught.value)
    for key in (1.5, None, [0]):
        with pytest.raises(vb.UsageError, match=r"runs\[\.\.\.\]"):
            runs[key]
    for target in (r, runs):
        for path in (42, None, 1.5, "a\x00b"):
            with pytest.raises(vb.UsageError) as caught:
                target.to_csv(path)
            assert "to_csv" in one_line(caught.value)
        for analytic in ("yes", None, 1):
            with pytest.raises(vb.UsageError, match="analytic"):
                vb.figure(target, analytic=analytic)
        with pytest.raises(vb.UsageError, match="set="):
            vb.figure(target, set={"virtual.r": 0.2})
    with pytest.raises(vb.UsageError, match="no runs"):
        vb.figure(runs[0:0])
    for seconds in (0, -1.0, math.nan, math.inf, 2 * SHORT, "1", True):  # (2 SHORT: more than the run)
        with pytest.raises(vb.UsageError) as caught:
            r.show(seconds=seconds)
        assert "seconds" in one_line(caught.value)
    with pytest.raises(vb.UsageError, match="seconds: 0.02 s is less than two frames"):
        r.show(seconds=SHORT, fps=30.0)  # one frame (every 13 dt = 33.8 ms, dt = 2.6 ms): nothing to play
    assert r.show(seconds=SHORT, fps=100.0).frames == 3  # a frame every 4 dt of 8 steps: steps 0, 4, 8
    for fps in (0, -30.0, math.nan, "30", None, 1e6):
        with pytest.raises(vb.VbicError) as caught:
            r.show(fps=fps)
        assert "fps" in one_line(caught.value)
    assert list(tmp_path.iterdir()) == []


ODD = [
    None, True, False, 0, -1, 1.5, -0.0, math.nan, math.inf, -math.inf, 10**400, 1j, "", " ", "x" * 300, "\x00",
    b"fig9", [], [0], [[1, 2]], (), {}, {"a": 1}, set(), object(), np.float64("nan"), np.int64(-7),
    np.array([1.0, 2.0]), np.zeros((2, 2, 2)), Ellipsis, print,
]  # fmt: skip


def hashable(value) -> bool:
    try:
        hash(value)
    except TypeError:
        return False
    return True


def ARGUMENTS(runs):
    """(name, call of one value, words any refusal names): every argument of every public function,
    the others valid (what an accepted value costs is a short run)."""
    r = runs[0]
    return [
        ("load.preset", lambda v: vb.load(v), ("preset",)),
        ("load.set", lambda v: vb.load("fig9", set=v), ("set", "virtual", "fig9")),
        ("load.set value", lambda v: vb.load("fig9", set={"virtual.K": v}), ("virtual.K",)),
        ("load.set key", lambda v: vb.load("fig9", set={v: 1.0}) if hashable(v) else None, ("set",)),
        ("simulate.preset", lambda v: vb.simulate(v, duration=SHORT), ("preset",)),
        ("simulate.set", lambda v: vb.simulate("fig9", set=v, duration=SHORT), ("set", "fig9")),
        ("simulate.duration", lambda v: vb.simulate("fig9", duration=v, case=0), ("duration",)),
        ("simulate.case", lambda v: vb.simulate("fig9", duration=SHORT, case=v), ("case",)),
        ("analysis.preset", lambda v: vb.analysis(v), ("preset",)),
        ("analysis.case", lambda v: vb.analysis("fig9", case=v), ("case",)),
        ("analysis.set", lambda v: vb.analysis("fig9", set=v), ("set", "fig9")),
        ("figure.preset", lambda v: vb.figure(v), ("preset",)),
        (
            "figure.set",
            lambda v: vb.figure("fig9", set=v if not isinstance(v, dict) else {**v, "duration": SHORT}),
            ("set", "fig9"),
        ),  # fmt: skip
        ("figure.analytic", lambda v: vb.figure(runs, analytic=v), ("analytic",)),
        ("serve.preset", lambda v: vb.serve(v, port=0, host="not a host!"), ("preset", "host")),
        ("serve.port", lambda v: vb.serve("fig4", port=v, host="not a host!"), ("port", "host")),
        ("serve.host", lambda v: vb.serve("fig4", port=0, host=v), ("host",)),
        ("serve.shared", lambda v: vb.serve("fig4", port=0, host="not a host!", shared=v), ("shared", "host")),
        ("Run[name]", lambda v: r[v], ("column",)),
        ("Runs[key]", lambda v: runs[v], ("runs[", "case")),
        ("Run.to_csv", lambda v: r.to_csv(v), ("to_csv", "cannot", "empty", "file")),
        ("Runs.to_csv", lambda v: runs.to_csv(v), ("to_csv", "cannot", "empty", "file")),
        ("Run.show.seconds", lambda v: r.show(seconds=v) if v is not None else None, ("seconds",)),
        ("Run.show.fps", lambda v: r.show(seconds=SHORT, fps=v), ("fps",)),
        ("Runs.figure.analytic", lambda v: runs.figure(analytic=v), ("analytic",)),
    ]


def test_every_argument_refuses_odd_values_with_a_vbic_error(runs, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # (a to_csv that accepts a value writes here)
    refused, escaped, unnamed = 0, [], []
    for name, call, words in ARGUMENTS(runs):
        for value in ODD:
            try:
                call(value)
            except vb.VbicError as err:
                text = one_line(err)
                said = isinstance(value, str) and value.strip() and value[:20] in text  # (names the value)
                if not (said or any(word in text for word in words)):
                    unnamed.append((name, value, text))
                refused += 1
            except Exception as err:  # what this test is for: nothing else escapes
                escaped.append(f"{name}({value!r:.40}) raised {type(err).__name__}: {err}")
    assert escaped == []
    assert unnamed == []
    assert refused > 0.8 * len(ODD) * len(ARGUMENTS(runs))  # (odd values are refused, almost all)
