"""The course site's HTML: the index and one page per preset (``vbic-demo site``).

Plain HTML with its style inline: no script, font, stylesheet or image from anywhere but the site's
own folder, and every link relative (the pages open from ``file://`` and from any static host). A
page holds the preset's replay (an ``<iframe>`` of its player page), its figure, its CSV, the
description and *Try this*, a parameter table per sweep case and eq. 14's read-outs per case.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass
from urllib.parse import quote

import numpy as np

from ..run.analysis import Readout
from ..scenario.preset import Preset

__all__ = ["CaseReadout", "PageText", "index_html", "page_html", "parameter_rows"]

STYLE = """
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: #222; margin: 0 auto;
       max-width: 1080px; padding: 0 18px 40px; }
h1 { font-size: 1.5em; margin: 18px 0 6px; } h2 { font-size: 1.15em; margin: 26px 0 8px; }
a { color: #1f5fa8; } nav { margin-top: 12px; font-size: 0.9em; }
.try { background: #fff6e5; border-left: 4px solid #f0a030; padding: 8px 12px; }
iframe.replay { width: 100%; height: 560px; border: 1px solid #ccc; }
img.figure { max-width: 100%; border: 1px solid #eee; }
table { border-collapse: collapse; font-size: 0.9em; margin: 6px 0 12px; }
th, td { border: 1px solid #ddd; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f4f4f4; } td.num { font-variant-numeric: tabular-nums; }
.cards { display: grid; grid-template-columns: repeat(auto-fill, minmax(300px, 1fr)); gap: 16px; }
.card { border: 1px solid #ddd; border-radius: 6px; padding: 10px; }
.card img { width: 100%; height: 160px; object-fit: contain; background: #fafafa; }
.card h2 { margin: 8px 0 4px; font-size: 1.05em; } .small { font-size: 0.85em; color: #555; }
"""

# (heading, unit) of the parameter table's columns: eq. 2's M_e, B_e, K_e, eq. 8's M_o, B_o, K_o, r, φ
PARAMETER_COLUMNS = (
    ("case", ""),
    ("M_e", "kg"),
    ("B_e", "N s/m"),
    ("K_e", "N/m"),
    ("M_o", "kg"),
    ("B_o", "N s/m"),
    ("K_o", "N/m"),
    ("r", "m"),
    ("φ", "deg"),
)


@dataclass(frozen=True)
class CaseReadout:
    """Eq. 14 of one case: its label, the read-out, the static dX (m, per axis) for a fixed object or
    None, and a note on where the analysis is only approximate ('' when it holds)."""

    label: str
    readout: Readout
    static: np.ndarray | None
    note: str = ""


@dataclass(frozen=True)
class PageText:
    """One preset's page: its name (the files' stem), title, description, *Try this*, the opening
    case's label, how the CSV is thinned (every ``csv_every`` control steps), and the tables' rows."""

    name: str
    title: str
    description: str
    try_this: str
    opening_label: str
    csv_every: int
    dt: float
    parameters: tuple[tuple[str, ...], ...]
    readouts: tuple[CaseReadout, ...]


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def href(file_name: str) -> str:
    """A relative link to a file of the site (its name quoted for a URL)."""
    return quote(file_name)


def matrix_text(m: np.ndarray) -> str:
    """A matrix as the preset writes it: its diagonal [a, b] when diagonal, else its rows."""
    m = np.asarray(m, dtype=float)
    if m.ndim == 1:
        return "[" + ", ".join(f"{v:g}" for v in m) + "]"
    if np.allclose(m, np.diag(np.diag(m))):
        return "[" + ", ".join(f"{v:g}" for v in np.diag(m)) + "]"
    return "[" + ", ".join(matrix_text(row) for row in m) + "]"


def parameter_rows(cases: tuple[Preset, ...]) -> tuple[tuple[str, ...], ...]:
    """One row per sweep case: M_e, B_e, K_e, M_o, B_o, K_o (diagonals), r, φ; an adaptive case's
    M_o, B_o, K_o are eqs. 21-23's, set by ζ, ω_n and M_max (shown in their place)."""
    rows = []
    for case in cases:
        e, v = case.params.endpoint, case.params.virtual
        if v.adaptive is not None:
            a = v.adaptive
            virtual = (
                f"adaptive: M_max {matrix_text(a.m_max)}",
                f"eq. 22: ζ {matrix_text(a.zeta)}",
                f"eq. 23: ω_n {matrix_text(a.omega_n)} rad/s",
            )
        else:
            virtual = (matrix_text(v.M), matrix_text(v.B), matrix_text(v.K))
        endpoint = (matrix_text(e.M), matrix_text(e.B), matrix_text(e.K))
        rows.append((case.label, *endpoint, *virtual, f"{v.r:g}", f"{v.phi_deg:g}"))
    return tuple(rows)


def _table(headings: list[str], rows: list[tuple[str, ...]]) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in headings)
    body = "".join("<tr>" + "".join(f'<td class="num">{_e(c)}</td>' for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _number(v: float) -> str:
    return f"{v:.3g}" if math.isfinite(v) else "–"


def readout_table(readouts: tuple[CaseReadout, ...]) -> str:
    """Per case and axis: the totals M = M_e + M_o, B, K, ω_n = √(K/M), ζ = B / (2√(KM)), and the
    static dX for a fixed object (eq. 14's balance K_e dX = K_o (d − dX − r))."""
    headings = ["case", "axis", "M kg", "B N s/m", "K N/m", "ω_n rad/s", "ζ", "static dX mm"]
    rows = []
    for c in readouts:
        for k, (axis, a) in enumerate(zip("xyz", c.readout.axes)):
            static = "–" if c.static is None else f"{1e3 * float(c.static[k]):+.1f}"
            numbers = (_number(a.M), _number(a.B), _number(a.K), _number(a.omega_n), _number(a.zeta))
            rows.append((c.label if k == 0 else "", axis, *numbers, static))
    notes = sorted({c.note for c in readouts if c.note} | {w for c in readouts for w in c.readout.warnings})
    return _table(headings, rows) + "".join(f'<p class="small">{_e(n)}</p>' for n in notes)


def _page(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(title)}</title><style>{STYLE}</style></head><body>\n{body}\n</body></html>\n"
    )


def page_html(p: PageText) -> str:
    """The preset's page (its files: NAME-replay.html, NAME.png, NAME.csv beside it)."""
    headings = [f"{h} {u}".strip() for h, u in PARAMETER_COLUMNS]
    rate = 1.0 / (p.csv_every * p.dt)
    thinned = "every control step" if p.csv_every == 1 else f"every {p.csv_every}th control step ({rate:.0f} rows/s)"
    app = f"<code>vbic-demo serve --preset {_e(p.name)}</code>"
    try_this = f'<p class="try"><b>Try this</b> (in the app, {app}): {_e(p.try_this)}</p>'
    body = f"""<nav><a href="index.html">← all presets</a></nav>
<h1>{_e(p.title)}</h1>
<p>{_e(p.description)}</p>
{try_this if p.try_this else ""}
<h2>Replay: {_e(p.opening_label)}</h2>
<p class="small">The case's 3-D scene as the app draws it, in simulated time, with the figure's first panel growing
beside the arm. Play, pause and drag the time bar at its foot; drag the scene to turn it.
<a href="{href(p.name + "-replay.html")}">Open the replay alone</a>.</p>
<iframe class="replay" src="{href(p.name + "-replay.html")}" title="replay of {_e(p.opening_label)}"></iframe>
<h2>The figure</h2>
<p><img class="figure" src="{href(p.name + ".png")}" alt="the reproduced figure of {_e(p.title)}"></p>
<p>The data: <a href="{href(p.name + ".csv")}" download>{_e(p.name)}.csv</a> (every case, {thinned}; the
columns are those of <code>vbic-demo run</code>).</p>
<h2>Parameters per case</h2>
{_table(headings, list(p.parameters))}
<h2>Eq. 14 read-outs (inside the sphere, a constant)</h2>
{readout_table(p.readouts)}
<p class="small">Made with <code>vbic-demo site</code>; the same data:
<code>vbic-demo run {_e(p.name)} --out {_e(p.name)}.csv</code>,
<code>vbic-demo figure {_e(p.name)} --out {_e(p.name)}.png</code>.</p>"""
    return _page(p.title, body)


def story(description: str) -> str:
    """The description's first sentence (the index's one-line story)."""
    text = " ".join(description.split())
    ends = [i + 1 for i, ch in enumerate(text) if ch == "." and i > 20 and (i + 1 == len(text) or text[i + 1] == " ")]
    return text[: ends[0]] if ends else text


def index_html(pages: list[PageText]) -> str:
    """The list of every preset: its title, its story, its figure's thumbnail, a link to its page."""
    cards = "\n".join(
        f"""<div class="card"><a href="{href(p.name + ".html")}">
<img src="{href(p.name + "-thumb.png")}" alt="the figure of {_e(p.title)}"></a>
<h2><a href="{href(p.name + ".html")}">{_e(p.title)}</a></h2><p class="small">{_e(story(p.description))}</p></div>"""
        for p in pages
    )
    body = f"""<h1>Vision-based impedance control: the course pages</h1>
<p>Each preset of vbic-demo, reproduced: a replay of its 3-D scene, its figure, its data and its parameters.
These pages need no server and no network.</p>
<div class="cards">
{cards}
</div>"""
    return _page("vbic-demo: the course pages", body)
