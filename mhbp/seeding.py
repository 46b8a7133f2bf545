"""One SeedSequence tree per run: every named stream (engine, tutor, controller) is a fixed child.

The child is picked by ``zlib.crc32`` of the stream name (stable across processes and Python
versions, unlike ``hash()``), so adding a new engine never shifts the streams of the others.
"""

from __future__ import annotations

import zlib

import numpy as np

from mhbp.errors import ConfigError


def stream_key(name: str) -> int:
    """The spawn key of stream ``name``: CRC-32 of its UTF-8 bytes."""
    return zlib.crc32(name.encode("utf-8"))


def named_stream(seed: int, name: str) -> np.random.Generator:
    """The run's generator for ``name``: ``SeedSequence(seed)``'s child keyed by :func:`stream_key`."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed {seed!r} is not a non-negative integer", hint="pass e.g. --seed 7")
    seq = np.random.SeedSequence(entropy=seed, spawn_key=(stream_key(name),))
    return np.random.Generator(np.random.PCG64(seq))
