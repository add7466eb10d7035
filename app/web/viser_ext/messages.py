"""viser's wire messages for the rest of the app: the classes the boundary decodes and the gate sends.

Private viser names used here: ``viser._messages`` (its message classes), ``viser.infra._messages.Message``.
"""

from __future__ import annotations

from viser import _messages as vm
from viser.infra._messages import Message

__all__ = ["Message", "vm"]

PRIVATE = ("viser._messages",)
