"""viser's player as one self-contained page: the client build with a recording inside it.

viser 1.1's ``StateSerializer.as_html`` puts a recording (``serialize()``'s bytes, base64) into its
built client (``viser/client/build/index.html``, one file with every script and style inlined) as
``window.__VISER_EMBED_DATA__``; the page then plays it with no server and no network (play, pause,
a time slider). Here the same page is made from bytes already serialized (a recording is kept as its
bytes: the page and the ``.viser`` file are one recording), titled, and wrapped for a notebook.

Private viser names used here: none; it reads viser's built client file, as ``as_html`` does.
"""

from __future__ import annotations

import base64
import functools
import html
from pathlib import Path

import viser

__all__ = ["iframe", "player_html"]

PRIVATE: tuple[str, ...] = ()  # (it reads viser's built client file, as viser's own ``as_html`` does)


@functools.cache
def _client_page() -> str:
    return (Path(viser.__file__).parent / "client" / "build" / "index.html").read_text(encoding="utf-8")


def player_html(recording: bytes, title: str = "", dark_mode: bool = False) -> str:
    """The player page of ``recording`` (a ``.viser`` file's bytes)."""
    page = _client_page()
    data = base64.b64encode(recording).decode("ascii")
    inject = (
        f'<script>window.__VISER_EMBED_DATA__="{data}";'
        f"window.__VISER_EMBED_CONFIG__={{darkMode:{'true' if dark_mode else 'false'}}};</script>"
    )
    if title:
        inject = f"<title>{html.escape(title)}</title>" + inject
        page = page.replace("<title>Viser</title>", "", 1)
    head_end = page.index("</head>")
    return page[:head_end] + inject + page[head_end:]


def iframe(page: str, height: int = 480) -> str:
    """``page`` in an iframe's ``srcdoc`` (a notebook's ``_repr_html_``: nothing to serve)."""
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" width="100%" height="{int(height)}" '
        'style="border:1px solid #ddd" allow="fullscreen"></iframe>'
    )
