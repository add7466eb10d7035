"""``Replay``: what ``Run.show()`` returns, the course kit's ``Recording`` of the run with a short repr.

The recorder (``app/record/``, shared with ``vbic-demo record``) keeps the whole recording in
``data``; a dataclass repr of it is megabytes of bytes, which Jupyter would store as the cell's
plain-text output beside the player. A ``Replay`` says what it holds in one line instead.
"""

from __future__ import annotations

import dataclasses

from ..record import Recording

__all__ = ["Replay"]


@dataclasses.dataclass(frozen=True, repr=False)
class Replay(Recording):
    """The run's 3-D replay: ``html()`` a page that plays offline, ``viser_bytes()`` the recording;
    Jupyter shows it inline (``_repr_html_``: the page in an iframe)."""

    @classmethod
    def of(cls, recording: Recording) -> Replay:
        return cls(**{f.name: getattr(recording, f.name) for f in dataclasses.fields(recording)})

    def __repr__(self) -> str:
        return (
            f"Replay({self.preset!r}, {self.label!r}: {self.seconds:.2f} s, {self.frames} frames, "
            f"{len(self.data) / 1e6:.2f} MB)"
        )
