"""``mhbp verify-thesis``: the shipped logs show what the thesis reported (CI runs this), and a
log that breaks its experiment's claim makes it exit 1 with a ✘ line."""

from __future__ import annotations

from mhbp.paths import LOGS_DIR
from mhbp.replay.shipped import SHIPPED
from tests.factories.report_runs import write_log
from tests.harness import invoke, run
from tests.report.test_thesis_claims import S, cycle, header, path
from recorders.events import RunEnded


def test_the_shipped_logs_show_what_the_thesis_reported() -> None:
    result = invoke("verify-thesis")
    lines = [line for line in result.output.splitlines() if line[:1] in "✔✘–"]
    assert result.code == 0, result.output
    assert len(lines) == len(SHIPPED) == len(list(LOGS_DIR.glob("*.mcap")))
    assert all(line.startswith("✔") for line in lines), result.output
    assert f"{len(SHIPPED)} of {len(SHIPPED)} log(s) show what the thesis reported" in result.output


def test_a_log_that_breaks_its_claim_fails(tmp_path) -> None:
    decided = cycle(1, similar=(7,), candidates=(path(1.5),), outcome="decide")
    bad = write_log(tmp_path / "bad-08.mcap", [header("experiment-08"), decided, RunEnded(t_ns=2 * S, reason="completed")])
    good = write_log(tmp_path / "good-05.mcap", [header("experiment-05"), cycle(1, similar=(7,)),
                                                 RunEnded(t_ns=2 * S, reason="completed")])
    result = invoke("verify-thesis", good, bad)
    assert result.code == 1, result.output
    lines = result.out.splitlines()
    assert lines[0].startswith("✔ experiment-05") and lines[1].startswith("✘ experiment-08")
    assert "1 decided" in lines[1] and "1 of 2 log(s)" in result.output


def test_a_missing_log_is_one_clear_line(tmp_path) -> None:
    result = run("verify-thesis", tmp_path / "nope.mcap")
    assert "no log file at" in result.one_error_line() and "✔" not in result.output
