"""The run header (event 0): the resolved config, seed, body and versions, and the run id derived from them."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from mhbp.config.engine_tables import complete
from mhbp.config.model import RunConfig
from recorders.events import RunStarted
from recorders.versions import current_versions


def run_id_for(config: RunConfig, seed: int, body_sha256: str) -> str:
    """``<experiment>-s<seed>-<10 hex>``: a hash of the resolved config (as its header carries it) and the
    body, so equal inputs share it."""
    return derived_run_id(config.experiment, complete(config).to_dict(), seed, body_sha256)


def derived_run_id(experiment: str, config: dict[str, Any], seed: int, body_sha256: str) -> str:
    """The derived run id of a config as written in a header (``config`` is ``RunConfig.to_dict()``)."""
    blob = json.dumps({"config": config, "seed": seed, "body": body_sha256}, sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(blob.encode()).hexdigest()[:10]
    return f"{experiment}-s{seed}-{digest}"


def make_header(config: RunConfig, seed: int, body: Any, run_id: str | None = None) -> RunStarted:
    """The run header for ``config``, ``seed`` and a loaded body (``run_id`` overrides the derived id);
    the config is written with the settings of every extra engine (:func:`engine_tables.complete`)."""
    config = complete(config)
    return RunStarted(
        t_ns=0,
        run_id=run_id if run_id is not None else run_id_for(config, seed, body.sha256),
        experiment=config.experiment,
        seed=seed,
        config=config.to_dict(),
        body_name=body.name,
        body_sha256=body.sha256,
        versions=current_versions(),
    )
