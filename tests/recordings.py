"""A ``.viser`` recording read back with its format's own layout, written here from viser's docstring (not
viser's reader): [8-byte size][zstd of: [8-byte msgpack size][msgpack {durationSeconds, messages,
viserVersion, binaryBufferLengths}][8-byte-aligned binary buffers]]; a message is (time, dict)."""

from __future__ import annotations

import base64
import re
from collections import defaultdict

import msgspec
import numpy as np
import zstandard


def read(data: bytes) -> dict:
    inner = int.from_bytes(data[:8], "little")
    raw = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=inner)
    assert len(raw) == inner
    size = int.from_bytes(raw[:8], "little")
    out = msgspec.msgpack.decode(raw[8 : 8 + size])
    offset, buffers = 8 + size, []
    for length in out["binaryBufferLengths"]:
        offset += -offset % 8
        buffers.append(raw[offset : offset + length])
        offset += length
    out["buffers"] = buffers
    return out


def embedded(page: str) -> bytes:
    """The recording inside a player page."""
    return base64.b64decode(re.search(r'__VISER_EMBED_DATA__="([A-Za-z0-9+/=]*)"', page).group(1))


def by_node(recording: dict, kind: str) -> dict[str, list[tuple[float, dict]]]:
    """node name → [(time, message), …] of the messages of type ``kind``."""
    out = defaultdict(list)
    for t, message in recording["messages"]:
        if message["type"] == kind:
            out[message["name"]].append((t, message))
    return out


def array(recording: dict, placeholder: dict) -> np.ndarray:
    """A binary placeholder's array ({"__binary_index", "dtype"})."""
    return np.frombuffer(recording["buffers"][placeholder["__binary_index"]], dtype=placeholder["dtype"])
