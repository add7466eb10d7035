"""docs/api.md, the Python API's reference, written from the docstrings of ``vbic_demo.__all__``.

    python scripts/api_reference.py          # rewrite docs/api.md
    python scripts/api_reference.py --check  # exit 1 if docs/api.md is not what the docstrings say

tests/test_docs_api.py runs the check, so a changed docstring comes with its regenerated page.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import vbic_demo as vb

OUT = Path(__file__).resolve().parent.parent / "docs" / "api.md"

INTRO = """\
# The Python API

`import vbic_demo as vb` drives the simulator from a notebook or a script: the same runs as
`vbic-demo run` (the arrays are the CSV's numbers, `to_csv` writes its file byte for byte), the
same figures as `vbic-demo figure`, eq. 14's read-outs, a 3-D replay, the app itself. A tour in a
notebook: [notebooks/tour.ipynb](notebooks/tour.ipynb) (it runs on Colab: its first cell installs
the project).

```python
import vbic_demo as vb

runs = vb.simulate("fig9")  # one Run per sweep case
r = runs[0]
r.label, r["fo_y"], r.t  # the CSV's columns as numpy arrays
vb.analysis("fig9").zeta  # eq. 14: zeta per axis
r.show()  # the run in 3-D, inline
```

`import vbic_demo` loads nothing heavy; each name loads what it needs on first use (no viser,
Pinocchio or numba until a run or the app needs them). Every error raised for bad input is a
`vb.VbicError`, one line naming the thing (a preset key, a case, a column, an argument).

## Speed

Measured by hand on the project's 2-core machine while other jobs kept its load average at 14
(`time.process_time()` and the wall clock around the call; five calls after a first, in one process):

| call | CPU | wall |
|---|---|---|
| `import vbic_demo` (the error classes only) | | 8-11 ms |
| `vb.simulate("fig4")` with the compiled step (numba) | 0.37 s (≈ 20 µs a step) | 0.75-0.81 s |
| the same, first call in a fresh interpreter | 1.0 s | 2.3 s |
| the same without numba (pure Python) | 0.88 s | 1.3 s |

`vb.simulate("fig4")` is 3 cases × 6 s at dt = 1 ms, 18,003 steps; a first call also imports
Pinocchio and loads the compiled kernel from its cache.
`tests/test_api.py` checks in a subprocess which modules `import vbic_demo` loads (none of those),
not how long it takes.

This page is written from the docstrings by `scripts/api_reference.py`.
"""

FUNCTIONS = ("presets", "load", "simulate", "figure", "analysis", "serve")
CLASSES = ("Preset", "Run", "Runs", "Analysis", "Server")


def signature(obj) -> str:
    """``(a: T = d, *, b=None) -> R`` with the annotations as written in the source."""
    sig = inspect.signature(obj)
    parts, star = [], False
    for p in sig.parameters.values():
        if p.name == "self":
            continue
        if p.kind is p.KEYWORD_ONLY and not star:
            parts.append("*")
            star = True
        if p.kind is p.VAR_POSITIONAL:
            star = True
        text = ("*" if p.kind is p.VAR_POSITIONAL else "**" if p.kind is p.VAR_KEYWORD else "") + p.name
        if p.annotation is not p.empty:
            text += f": {_annotation(p.annotation)}"
        if p.default is not p.empty:
            text += f" = {p.default!r}" if p.annotation is not p.empty else f"={p.default!r}"
        parts.append(text)
    out = f"({', '.join(parts)})"
    if sig.return_annotation is not sig.empty:
        out += f" -> {_annotation(sig.return_annotation)}"
    return out


def _annotation(a) -> str:
    return a if isinstance(a, str) else getattr(a, "__name__", repr(a))


def doc(obj) -> str:
    return inspect.cleandoc(obj.__doc__ or "")


def members(cls) -> list[str]:
    """The public properties and methods a class defines, with their docstrings."""
    out = []
    for name, value in cls.__dict__.items():
        if name.startswith("_") and name not in ("__getitem__", "__len__"):
            continue
        if isinstance(value, property):
            out.append(f"- `.{name}`: {doc(value)}" if value.__doc__ else f"- `.{name}`")
        elif inspect.isfunction(value) and value.__doc__:
            shown = {"__getitem__": "[key]", "__len__": "len()"}.get(name, f".{name}{signature(value)}")
            text = doc(value).replace("\n", "\n  ")
            out.append(f"- `{shown}`: {text}")
    return out


def render() -> str:
    lines = [INTRO, "## Functions", ""]
    for name in FUNCTIONS:
        f = getattr(vb, name)
        lines += [f"### `vb.{name}`", "", "```python", f"vb.{name}{signature(f)}", "```", "", doc(f), ""]
    lines += ["## Classes", ""]
    for name in CLASSES:
        cls = getattr(vb, name)
        lines += [f"### `vb.{name}`", "", doc(cls), ""]
        listed = members(cls)
        if listed:
            lines += listed + [""]
    lines += ["## Errors", "", "Every class below is a `vb.VbicError`; catch that one to catch them all.", ""]
    errors = [name for name in vb.__all__ if name not in FUNCTIONS + CLASSES]
    for name in errors:
        cls = getattr(vb, name)
        bases = ", ".join(b.__name__ for b in cls.__bases__)
        lines += [f"### `vb.{name}`", "", f"({bases}) {doc(cls)}", ""]
    missing = set(vb.__all__) - set(FUNCTIONS) - set(CLASSES) - set(errors)
    assert not missing, missing
    return "\n".join(lines).rstrip() + "\n"


def main(argv: list[str]) -> int:
    text = render()
    if argv[1:] == ["--check"]:
        if OUT.read_text() != text:
            print(f"{OUT} is out of date: run python scripts/api_reference.py")
            return 1
        return 0
    OUT.write_text(text)
    print(f"{OUT}: {len(text.splitlines())} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
