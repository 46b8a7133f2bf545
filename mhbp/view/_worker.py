"""A rendering process of :mod:`mhbp.view.pool`: ``python -m mhbp.view._worker FD``."""

from __future__ import annotations

import sys

from mhbp.view.pool import serve

if __name__ == "__main__":
    serve(int(sys.argv[1]))
