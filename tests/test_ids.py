"""The one run-id rule (``mhbp.ids``), as recording and projection apply it."""

from __future__ import annotations

import pytest

from mhbp.errors import ConfigError, LogError
from mhbp.ids import KEY_MAX, RUN_ID_MAX, run_id_problem
from mhbp.run.options import check_run_id
from projections.base import check_header
from recorders.events import RunStarted


@pytest.mark.parametrize("good", ["a", "my-run-1", "Run_2.b", "9" * RUN_ID_MAX])
def test_good_run_ids(good: str) -> None:
    assert run_id_problem(good) is None
    check_run_id(good)


@pytest.mark.parametrize(
    ("bad", "why"),
    [("", "non-empty"), ("-run", "start with"), (".x", "start with"), ("a b", "' '"), ("a/b", "'/'"),
     ("run\n", "'\\n'"), ("é", "start with"), (None, "non-empty"), ("x" * (RUN_ID_MAX + 1), f"at most {RUN_ID_MAX}")],
)
def test_bad_run_ids_say_why(bad, why: str) -> None:
    problem = run_id_problem(bad)
    assert problem is not None and why in problem
    with pytest.raises(ConfigError, match="is not usable"):
        check_run_id(bad)


def _header(run_id: str) -> RunStarted:
    return RunStarted(t_ns=0, run_id=run_id, experiment="baseline", seed=0, config={}, body_name="atlas",
                      body_sha256="0" * 64, versions={})


def test_projections_take_derived_keys_longer_than_a_run_id_up_to_their_limit() -> None:
    scratch = "replay-" + "r" * RUN_ID_MAX + "-p4194304"
    assert RUN_ID_MAX < len(scratch) <= KEY_MAX
    check_header(_header(scratch), "log")
    with pytest.raises(LogError, match=f"at most {KEY_MAX}"):
        check_header(_header("r" * (KEY_MAX + 1)), "log")
    with pytest.raises(LogError, match="not usable as a key"):
        check_header(_header("../etc"), "log")
