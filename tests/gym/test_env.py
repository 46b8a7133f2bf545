"""The Gymnasium environments (``mhbp.gym``): Gymnasium's own checker, the spaces and their mapping,
episodes and seeding, and the options an environment refuses (real MuJoCo, no Neo4j)."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mhbp.gym
from mhbp.errors import ConfigError, LogError
from mhbp.gym.env import MhbpEnv
from mhbp.tasks.poses import LOW_POSES, RIGHT_ARM
from recorders.events import ActionChosen, EpisodeStarted, MacroActionCreated, RunEnded
from recorders.reader import open_log

IDS = sorted(mhbp.gym.ENV_TASKS)


def make(env_id: str, tmp_path: Path, **options) -> MhbpEnv:
    return gymnasium.make(env_id, minutes=options.pop("minutes", 1), log_dir=tmp_path / "logs", **options)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_s_checker_passes(env_id: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # the checker makes more environments from the spec: none writes here
    env = make(env_id, tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    env.close()
    assert [str(w.message) for w in caught] == []
    logs = sorted((tmp_path / "logs").glob("*.mcap"))
    assert logs and all(open_log(p).status().complete for p in logs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["logs"]


def test_the_ids_register_on_import_and_the_module_form_works(tmp_path: Path) -> None:
    assert set(IDS) == {"mhbp/ArmOverHead-v0", "mhbp/ArmOverHeadDistractor-v0", "mhbp/Reach-v0"}
    assert all(env_id in gymnasium.registry for env_id in IDS)
    assert mhbp.gym.register_envs() == []  # registering again adds nothing (and warns nothing)
    env = gymnasium.make("mhbp.gym:mhbp/Reach-v0", minutes=1, log_dir=tmp_path)
    assert env.unwrapped.task == "reach" and env.spec.id == "mhbp/Reach-v0"
    env.close()


def test_observations_are_the_perceptions_and_actions_the_learners_moves(tmp_path: Path) -> None:
    env = make("mhbp/Reach-v0", tmp_path).unwrapped
    assert env.observation_names == (*RIGHT_ARM, "Target.x", "Target.y", "Target.z")
    assert env.observation_space.shape == (9,) and env.action_space.n == 13
    obs, info = env.reset(seed=2)
    env.close()
    # the first observation: the episode's low pose as the agent perceived it, and the task's target
    events = list(open_log(env.logs[0]).events())
    start = next(e for e in events if isinstance(e, EpisodeStarted))
    assert np.allclose(obs[:6], LOW_POSES[start.pose], atol=1e-6)
    assert np.allclose(obs[6:], start.target, atol=1e-6) and info == {"t_s": 2.0, "task_episode": 0, "run_over": False}
    labels = [m.label for m in env._engine.moves]
    assert labels[0] == "stay" and labels[1:3] == ["RArmUsy-0.6", "RArmUsy+0.6"] and labels[-1] == "RArmMwx+0.6"


def test_an_action_moves_its_joint_and_is_logged_at_its_instant(tmp_path: Path) -> None:
    env = make("mhbp/ArmOverHead-v0", tmp_path).unwrapped
    obs, info = env.reset(seed=0)
    before = obs.copy()
    obs, reward, terminated, truncated, info = env.step(4)  # RArmShx +0.6
    assert not terminated and not truncated and info["t_s"] == 2.5
    assert obs[1] == pytest.approx(min(before[1] + 0.6, env.observation_space.high[1]), abs=1e-6)
    env.close()
    events = list(open_log(env.logs[0]).events())
    k = next(i for i, e in enumerate(events) if isinstance(e, ActionChosen))
    chosen, macro = events[k], events[k + 1]
    assert (chosen.t_ns, chosen.engine, chosen.action, chosen.label) == (2_000_000_000, "gym", 4, "RArmShx+0.6")
    assert isinstance(macro, MacroActionCreated) and macro.t_ns == chosen.t_ns and macro.engine == "gym"
    assert macro.calls[0].function == "function_0007" and macro.calls[0].params == {"motor": "RArmShx", "delta": 0.6}
    assert isinstance(events[-1], RunEnded) and events[-1].reason == "interrupted"


def test_episodes_truncate_at_the_task_s_reset_and_reset_goes_on_with_the_run(tmp_path: Path) -> None:
    env = make("mhbp/ArmOverHead-v0", tmp_path, minutes=1).unwrapped
    env.reset(seed=4)
    log = env.log_path
    steps, rewards, infos = 0, [], []
    while True:
        _, reward, terminated, truncated, info = env.step(0)
        assert not terminated
        steps += 1
        rewards.append(reward)
        if truncated:
            break
    assert info["t_s"] == 20.0 and info["task_episode"] == 0 and steps == 36  # 2.0 s … 19.5 s, one decision each 0.5 s
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(0)
    obs, info = env.reset()
    assert env.log_path == log and info == {"t_s": 21.5, "task_episode": 1, "run_over": False}  # the same run goes on
    with pytest.raises(ConfigError, match="is not one of its 13 actions"):
        env.step(13)
    env.close()
    assert env.logs == [log] and open_log(log).status().complete


def test_a_run_s_end_then_a_new_run_whose_seed_comes_from_the_first(tmp_path: Path) -> None:
    seeds = []
    for _ in range(2):
        env = make("mhbp/ArmOverHead-v0", tmp_path, minutes=0.5).unwrapped
        env.reset(seed=11)
        truncations = 0
        while True:
            _, _, _, truncated, info = env.step(0)
            truncations += truncated
            if info["run_over"]:
                break
            if truncated:
                env.reset()
        assert truncated and truncations == 2 and 30.0 <= info["t_s"] < 31.0  # one whole episode, then the run's end
        env.reset()  # the next run: its seed drawn from the environment's generator
        env.close()
        headers = [open_log(p).header for p in env.logs]
        assert [h.seed for h in headers][0] == 11 and len(headers) == 2
        seeds.append(headers[1].seed)
    assert seeds[0] == seeds[1] != 11
    assert len(set((tmp_path / "logs").glob("*.mcap"))) == 4  # two envs, two runs each: no log replaced


def test_reset_in_the_middle_of_an_episode_starts_a_new_run(tmp_path: Path) -> None:
    env = make("mhbp/ArmOverHead-v0", tmp_path).unwrapped
    env.reset(seed=1)
    env.step(3)
    first = env.log_path
    env.reset()
    assert env.log_path != first and env.logs == [first]
    assert open_log(first).status().ended == "interrupted"
    env.close()


@pytest.mark.parametrize(("options", "expected"), [
    ({"minute": 3}, "unknown option 'minute' of the mHBP environment (did you mean 'minutes'"),
    ({"minutes": 0}, "minutes = 0 must be a number of simulated minutes in (0, 1440]"),
    ({"minutes": True}, "minutes = True must be a number"),
    ({"minutes": float("nan")}, "minutes = nan must be a number"),
    ({"task": "reech"}, "task 'reech' is not a benchmark task (did you mean 'reach'"),
    ({"render_mode": "human"}, "render_mode 'human': the mHBP environment renders nothing"),
    ({"delta": 0}, "delta"),
    ({"delta": "big"}, "delta"),
    ({"look": "yes"}, "look = 'yes' must be true or false"),
    ({"log_path": "run.log"}, "log_path run.log must end in .mcap"),
    ({"log_path": "missing/run.mcap"}, "log_path missing/run.mcap: its folder missing does not exist"),
    ({"log_dir": "a", "log_path": "b.mcap"}, "give log_dir or log_path, not both"),
    ({"log_dir": "no/such/folder"}, "log_dir no/such/folder: its parent folder no/such does not exist"),
    ({"log_dir": 3}, "log_dir = 3 must be a path"),
])
def test_bad_options_are_refused_in_one_line(options: dict, expected: str, tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as info:
        MhbpEnv(**options)
    assert expected in str(info.value) and "\n" not in str(info.value)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_log_dir_that_is_a_file_and_a_taken_log_path_are_refused(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="log_dir .*file is not a folder"):
        MhbpEnv(log_dir=tmp_path / "file")
    taken = tmp_path / "taken.mcap"
    taken.write_bytes(b"mine")
    env = MhbpEnv(log_path=taken, minutes=1)
    with pytest.raises(LogError, match="exists"):
        env.reset(seed=0)
    assert taken.read_bytes() == b"mine"
    env = MhbpEnv(log_path=tmp_path / "one.mcap", minutes=1)
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="names the log of one run"):
        env.reset(seed=1)
    env.close()
    assert open_log(tmp_path / "one.mcap").status().complete


def test_step_before_reset_and_reset_options_are_refused(tmp_path: Path) -> None:
    env = make("mhbp/ArmOverHead-v0", tmp_path).unwrapped
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(0)
    with pytest.raises(ConfigError, match="takes no reset options"):
        env.reset(seed=0, options={"pose": 3})
    env.close()
    env.close()  # twice is fine
