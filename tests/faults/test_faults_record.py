"""``mhbp record`` given a bad config, experiment name, option or body: one ``error:`` line that
names the file / key / value, a non-zero exit, and no log (nor ``.partial``) written; an existing
log at ``-o`` is left as it was.

Refusals that happen before Neo4j is reached run with Neo4j pointed at a dead port (so a test
would also catch a check that came too late: the error would then be about Neo4j). Refusals that
the engines or the body raise while the run is set up need a real graph connection, so those cases
use the dev Neo4j.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.harness import DEAD_NEO4J_URI, neo4j_env, run

pytestmark = pytest.mark.mujoco  # mhbp record in child processes

ONE_MOTOR = (
    '<mujoco><worldbody><body name="arm"><joint name="j" type="hinge" range="-1 1" limited="true"/>'
    '<geom type="capsule" size=".05 .2"/></body></worldbody><actuator><position joint="j" kp="10"/></actuator></mujoco>'
)
"""A body that can be driven (one motor) but has no hands or head for the scripted tutor to look at."""

FILES = {
    "malformed.toml": "[run\nsim_seconds = 1\n",
    "unknown_key.toml": 'extends = "baseline"\n[run]\nsim_secnds = 2\n',
    "unknown_table.toml": 'extends = "baseline"\n[decison]\nmax_hops = 3\n',
    "wrong_type.toml": 'extends = "baseline"\n[run]\nsim_seconds = "two"\n',
    "cycle_a.toml": 'extends = "cycle_b.toml"\n',
    "cycle_b.toml": 'extends = "cycle_a.toml"\n',
    "bad_parent.toml": 'extends = "experimnt-08"\n',
    "unknown_motor.toml": 'extends = "baseline"\n[micro_actions]\nout_motors = ["RArmEIy"]\n',
    "unknown_focus.toml": 'extends = "baseline"\n[perception]\nfocus = ["NoSuchMotor"]\n',
    "unknown_task.toml": 'extends = "baseline"\n[tutor]\ntask = "wave_hands"\n',
    "inert.xml": '<mujoco><worldbody><body name="box"><freejoint/><geom type="box" size=".1 .1 .1"/></body></worldbody></mujoco>',
    "broken.xml": "<mujoco><worldbody>",
    "one_motor.xml": ONE_MOTOR,
}

# (arguments after `mhbp record`, what the one error line must contain)
BEFORE_NEO4J = {
    "malformed TOML": (["malformed.toml"], ["malformed.toml:1:5", "not valid TOML"]),
    "unknown key": (["unknown_key.toml"], ["unknown_key.toml", "[run]", "'sim_secnds'", "did you mean 'sim_seconds'"]),
    "unknown table": (["unknown_table.toml"], ["unknown_table.toml", "'decison'", "did you mean 'decision'"]),
    "wrong type": (["wrong_type.toml"], ["wrong_type.toml", "[run] sim_seconds must be a number", "'two'"]),
    "extends cycle": (["cycle_a.toml"], ["cycle in 'extends'", "cycle_a.toml -> ", "cycle_b.toml -> ", "cycle_a.toml"]),
    "unknown parent": (["bad_parent.toml"], ["experimnt-08", "did you mean 'experiment-08'"]),
    "unknown experiment": (["experimnt-08"], ["unknown experiment 'experimnt-08'", "did you mean 'experiment-08'"]),
    "missing config file": (["nowhere.toml"], ["nowhere.toml does not exist"]),
    "tutor bogus": (["baseline", "--tutor", "bogus"], ["--tutor 'bogus'", "scripted, human, none"]),
    "tutor typo": (["baseline", "--tutor", "humann"], ["did you mean 'human'"]),
    "negative sim seconds": (["baseline", "--sim-seconds", "-1"], ["--sim-seconds -1.0"]),
    "nan sim seconds": (["baseline", "--sim-seconds", "nan"], ["--sim-seconds nan"]),
    "negative seed": (["baseline", "--seed", "-1"], ["--seed -1"]),
    "seed too large for the header": (["baseline", "--seed", str(10**23)], [f"--seed {10**23} is too large", "2**63 - 1"]),
    "missing body": (["baseline", "--body", "nope.xml"], ["body 'nope.xml' not found"]),
    "body that is not MJCF": (["baseline", "--body", "broken.xml"], ["MJCF file broken.xml cannot be loaded", "XML"]),
    "body with no motor": (["baseline", "--body", "inert.xml"], ["inert.xml", "nothing the controller can drive"]),
    "output folder missing": (["baseline", "-o", "no-such-folder/x.mcap"], ["output folder no-such-folder does not exist"]),
    "output is a folder": (["baseline", "-o", "."], ["output . is a directory"]),
}

AT_SETUP = {
    "unknown out motor": (["unknown_motor.toml"], ["micro_actions.out_motors", "'RArmEIy'"]),
    "unknown focus motor": (["unknown_focus.toml"], ["perception.focus", "'NoSuchMotor'"]),
    "unknown tutor task": (["unknown_task.toml"], ["unknown scripted tutor task 'wave_hands'", "right_hand_above_head"]),
    "body the tutor cannot look at": (["baseline", "--set", "tutor.task=right_hand_above_head", "--body", "one_motor.xml"], ["'one_motor'", "right_hand", "right_hand_above_head"]),
}


@pytest.fixture()
def work(tmp_path: Path) -> Path:
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "previous.mcap").write_bytes(b"the previous log")
    return tmp_path


def _refused(work: Path, args: list[str], needles: list[str], env: dict | None = None) -> str:
    before = {p.name: p.read_bytes() for p in work.iterdir()}
    extra = [] if "-o" in args else ["-o", "previous.mcap", "--force"]  # --force: replaced only by a run that ends well
    extra += [] if "--sim-seconds" in args else ["--sim-seconds", "1"]
    result = run("record", *args, *extra, "-q", cwd=work, env=env)
    line = result.one_error_line()
    for needle in needles:
        assert needle in line, f"{needle!r} not in: {line}"
    assert result.out == ""
    after = {p.name: p.read_bytes() for p in work.iterdir()}
    assert after == before, f"files changed: {sorted(set(after) ^ set(before))}"  # no log, no .partial, previous kept
    return line


@pytest.mark.parametrize("case", list(BEFORE_NEO4J))
def test_refused_before_anything_is_written(work: Path, case: str) -> None:
    args, needles = BEFORE_NEO4J[case]
    line = _refused(work, args, needles)
    assert "Neo4j" not in line, "refused before Neo4j is needed"


@pytest.mark.parametrize("case", list(AT_SETUP))
def test_refused_at_setup_leaves_no_partial(work: Path, case: str, neo4j_settings) -> None:
    args, needles = AT_SETUP[case]
    _refused(work, args, needles, env=neo4j_env(neo4j_settings))


def test_neo4j_down_is_one_line_and_no_log(work: Path) -> None:
    """--graph live (the default) writes the graph, so it needs the server: one line naming it."""
    line = _refused(work, ["baseline"], [f"no Neo4j answers at {DEAD_NEO4J_URI}", "mhbp db start"])
    assert "Connection refused" in line


def test_wrong_neo4j_password_is_one_line_and_no_log(work: Path, neo4j_settings) -> None:
    env = {**neo4j_env(neo4j_settings), "NEO4J_PASSWORD": "not-the-password"}
    _refused(work, ["baseline"], ["refused the credentials of user", "NEO4J_PASSWORD"], env=env)
