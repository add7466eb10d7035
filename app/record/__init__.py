"""The course kit: a preset case's 3-D scene recorded headless (``record``), and the static course site.

``record(preset, case=0, *, seconds=None, fps=30.0, set=None) -> Recording``; ``Recording.html()``
is a page that plays with no server and no network, ``Recording.viser_bytes()`` the bare recording.
"""

from .recorder import Recording, record

__all__ = ["Recording", "record"]
