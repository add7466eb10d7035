"""One colour table: every colour the app draws with is named in ``app/colours.py`` and nowhere else.

Read from the source with ``ast``: outside ``colours.py`` no module holds a ``"#rrggbb"`` string, a
literal colour passed as ``color=``/``colors=``/``stroke=`` (an RGB triple or a colour's name), or a
literal triple made a ``uint8`` array (a colour, not a shape). The table's own numbers are checked against what
they say they are.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from vbic_demo import colours

APP = Path(__file__).resolve().parents[1] / "app"
HEX = re.compile(r"^#[0-9a-fA-F]{6}$")
COLOUR_KEYWORDS = {"color", "colors", "stroke", "fill", "facecolor", "edgecolor"}


def literal_colours(source: str, where: str) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and HEX.match(node.value):
            found.append(f"{where}:{node.lineno}: {node.value!r}")
        elif isinstance(node, ast.keyword) and node.arg in COLOUR_KEYWORDS:
            if isinstance(node.value, (ast.Constant, ast.Tuple)):
                found.append(f"{where}:{node.value.lineno}: {ast.unparse(node)}")
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "array" and node.args:
            first = node.args[0]
            ints = isinstance(first, ast.Tuple) and all(
                isinstance(e, ast.Constant) and type(e.value) is int for e in first.elts
            )
            if ints and len(first.elts) == 3 and "uint8" in ast.unparse(node):  # (an RGB array, not a shape)
                found.append(f"{where}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_no_colour_is_written_outside_the_table():
    found = [
        hit
        for path in sorted(APP.rglob("*.py"))
        if path.name != "colours.py"
        for hit in literal_colours(path.read_text(), str(path.relative_to(APP)))
    ]
    assert not found, "colours outside app/colours.py (name them there):\n" + "\n".join(found)


def test_the_check_finds_each_kind_of_literal_colour():
    source = (
        "import numpy as np\n"
        "a = '#1f77b4'\n"
        "scene.add_icosphere('/x', color=(255, 40, 30))\n"
        "client.add_notification('t', 'b', color='yellow')\n"
        "lines(colors=np.array((20, 20, 20), np.uint8))\n"
        "np.array((20, 20, 20), np.uint8)\n"
        "np.zeros((1, 2, 3), np.float32)\n"  # a shape, not a colour
    )
    assert sorted(hit.split(":")[1] for hit in literal_colours(source, "m.py")) == ["2", "3", "4", "5", "6"]


def test_the_table_s_colours_are_what_they_say():
    """RGB triples in 0-255; the plots' hex strings parse back to them; a thing keeps its colour: the live
    plots' series are the figures' palette, and the caption names one word per palette colour."""
    triples = {n: v for n, v in vars(colours).items() if n.isupper() and isinstance(v, tuple) and len(v) == 3}
    assert triples and all(all(isinstance(c, int) and 0 <= c <= 255 for c in v) for v in triples.values())
    assert colours.rgb_of("#c020c0") == (192, 32, 192) and colours.rgb_of(colours.PALETTE[0]) == (31, 119, 180)
    assert (colours.BLUE, colours.ORANGE, colours.RED) == (colours.PALETTE[0], colours.PALETTE[1], colours.PALETTE[3])
    assert len(colours.PALETTE_NAMES) == len(colours.PALETTE) == len(set(colours.PALETTE))
    red, green, blue = colours.LED
    assert red > 200 and green < 60 and blue < 60, "the LED is red"
    r, g, b = colours.rgb_of(colours.F_VIRTUAL_LINE)
    assert all(abs(x - y) <= 10 for x, y in zip((r, g, b), colours.F_VIRTUAL)), "F_o: one magenta, curve and arrow"
