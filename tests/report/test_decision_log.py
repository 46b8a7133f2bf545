"""Printing Decision Engine cycles in the thesis's style (figs. 43, 44, 48, 49)."""

from __future__ import annotations

import typer

from mhbp.cli import decisions as cli_decisions
from mhbp.report.decision_log import Summary, decision_lines, sim_time
from recorders.events import CandidatePath, DecisionMade, MacroActionCreated, MicroCall, StateCreated
from tests.harness import invoke


def _cycle(t_ns: int, state: int, outcome: str, candidates=(), similar=(), chosen=None, reason="r"):
    return [
        StateCreated(t_ns=t_ns, state_id=state, perception_ids=(1, 2), values={"A": 0.5}),
        DecisionMade(t_ns=t_ns, cycle=1, state_id=state, similar_states=tuple(similar), candidates=tuple(candidates),
                     chosen=chosen, best_value=candidates[0].value if candidates else None, outcome=outcome, reason=reason),
    ]


def test_sim_time_is_exact():
    assert sim_time(12_500_000_000) == "t=12.500s"
    assert sim_time(999_999) == "t=0.000s"
    assert sim_time(61_007_000_000) == "t=61.007s"


def test_undecided_cycle_reads_like_fig_43():
    events = _cycle(2_000_000_000, 62435, "brainstorm",
                    reason="no path (policy) was found - CANNOT DECIDE based on experience")
    lines = list(decision_lines(events))
    assert lines[0] == "t=2.000s - DecisionEngine - Created a new State node with id=62435"
    assert "t=2.000s - DecisionEngine - number of similar states found:0" in lines
    assert lines[-2].endswith("no path (policy) was found - CANNOT DECIDE based on experience")
    assert lines[-1].endswith("Created Brainstorm action")


def test_paths_per_state_like_fig_48_and_decision_copies_like_fig_49():
    p1 = CandidatePath(start_state=17076, node_ids=(17076, 9), rewards=(2.0,), steps=1, value=2.0, action_ids=(5,))
    p2 = CandidatePath(start_state=13478, node_ids=(13478, 7), rewards=(-0.5,), steps=1, value=-0.5, action_ids=(3,))
    p3 = CandidatePath(start_state=13478, node_ids=(13478, 7, 8, 11), rewards=(-0.5, -0.5), steps=3, value=-1.0,
                       action_ids=(3, 4))
    events = _cycle(5_250_000_000, 17300, "decide", [p1, p2, p3], [17076, 16883, 13478], chosen=0, reason="decided")
    events.append(MacroActionCreated(t_ns=5_250_000_000, action_id=17301, engine="decision",
                                     calls=(MicroCall("function_0004"),), parents=(5,)))
    events.append(MacroActionCreated(t_ns=5_250_000_000, action_id=17302, engine="brainstorm",
                                     calls=(MicroCall("function_0004"),)))
    summary = Summary()
    text = [line.split(" - DecisionEngine - ")[1] for line in decision_lines(events, summary=summary)]
    assert text[2:8] == [
        "processed path number 1 starting in state 17076; path(policy)Value = 2.0",
        "state 1 - number of paths found:1",
        "state 2 - number of paths found:0",
        "processed path number 1 starting in state 13478; path(policy)Value = -0.5",
        "processed path number 2 starting in state 13478; path(policy)Value = -1.0",
        "state 3 - number of paths found:2",
    ]
    assert text[8] == "number of similar states found:3"
    assert text[-1] == "Created DecisionEngine action with id=17301 (replays 5)"
    assert summary.cycles == 1 and summary.outcomes == {"decide": 1} and summary.replayed == 1


def test_cycles_limit():
    events = _cycle(1_000_000_000, 10, "nothing") + _cycle(2_000_000_000, 20, "babble")
    summary = Summary()
    lines = list(decision_lines(events, cycles=1, summary=summary))
    assert summary.cycles == 1 and not any("id=20" in line for line in lines)


def _app() -> typer.Typer:
    app = typer.Typer()
    app.callback()(lambda: None)
    cli_decisions.register(app)
    return app


def test_cli_missing_log_is_one_clear_error(tmp_path):
    result = invoke("decisions", str(tmp_path / "nope.mcap"), app=_app())
    assert result.code != 0
    assert "no log file" in str(result.exception) or "no log file" in result.output


def test_cli_help_explains_the_command():
    result = invoke("decisions", "--help", app=_app())
    assert result.code == 0 and "Decision Engine" in result.output and "--cycles" in result.output


def test_cli_prints_a_recorded_log(tmp_path):
    from recorders.events import RunEnded, RunStarted
    from recorders.writer import LogWriter

    path = tmp_path / "run.mcap"
    header = RunStarted(t_ns=0, run_id="r", experiment="baseline", seed=1, config={}, body_name="atlas",
                        body_sha256="0" * 64, versions={})
    p1 = CandidatePath(start_state=3, node_ids=(3, 4), rewards=(-5.0,), steps=1, value=-5.0, action_ids=(2,))
    with LogWriter(path, header) as writer:
        events = _cycle(1_500_000_000, 7, "babble", [p1], [3], reason="no path (policy) beats it")
        for event in events + _cycle(2_500_000_000, 9, "nothing"):
            writer.write(event)
        writer.close(RunEnded(t_ns=3_000_000_000, reason="completed"))
    result = invoke("decisions", str(path), "--cycles", "1", app=_app())
    assert result.code == 0, result.output
    lines = result.output.splitlines()
    assert lines[0] == "t=1.500s - DecisionEngine - Created a new State node with id=7"
    assert "t=1.500s - DecisionEngine - processed path number 1 starting in state 3; path(policy)Value = -5.0" in lines
    assert "Lets do some babbling" in lines[-2] and "id=9" not in result.output
    assert lines[-1].startswith("1 Decision Engine cycle(s): babble 1")
