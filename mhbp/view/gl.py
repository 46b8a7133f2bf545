"""Checks made before MuJoCo is imported by a command that renders: ``import mujoco`` itself fails
with a bare ``RuntimeError`` when ``MUJOCO_GL`` names no backend it knows, so the commands of this
package import it through :func:`import_mujoco` first and say what to set instead.
"""

from __future__ import annotations

import os

from mhbp.errors import ViewError


def import_mujoco() -> None:
    """Import MuJoCo, or raise one :class:`ViewError` naming a ``MUJOCO_GL`` it refuses and the fix."""
    try:
        import mujoco  # noqa: F401  # deferred: imported here for its check of MUJOCO_GL
    except RuntimeError as exc:
        if "MUJOCO_GL" not in str(exc):
            raise
        raise ViewError(
            f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} is not an OpenGL backend MuJoCo knows",
            hint="for offscreen rendering set MUJOCO_GL=egl or MUJOCO_GL=osmesa, or unset it to use the first that works",
        ) from None
