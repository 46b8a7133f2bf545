"""Per-simulated-minute curves of a long run (the thesis's 3-hour experiment 11): how long the
right hand was over the head, how many tutor rewards came, how many Decision cycles decided.

Hand over head is read from the logged ``JointStates`` (``run.joint_state_hz`` samples a
second): the body's MJCF is posed with those motor positions at its initial root pose and the
``right_hand`` and ``head`` sites compared, so it is the task in the body's own frame (the
scripted tutor looks at the world frame; the two differ only while the body is tilted). A
minute's hand-over-head time is the share of its samples with the hand up, times 60 s (the
samples come at about ``joint_state_hz``, not exactly: they follow the micro-action steps).

:func:`summary` is what ``data/golden/experiment-11-3h.json`` holds: the event counts, a
fingerprint over the events' canonical JSON, and the curves; :func:`prefix` is the same over the
first minutes only, which a shorter re-recording must reproduce exactly.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from recorders.events import DecisionMade, Event, FeedbackGiven, JointStates, RunEnded, RunStarted, to_dict

MINUTE_NS = 60_000_000_000


@dataclass
class Minute:
    minute: int
    samples: int = 0
    over: int = 0
    tutor_rewards: int = 0
    decisions: int = 0
    cycles: int = 0

    def row(self) -> dict[str, Any]:
        share = self.over / self.samples if self.samples else 0.0
        return {"minute": self.minute, "hand_over_head_s": round(60.0 * share, 3), "joint_samples": self.samples,
                "tutor_rewards": self.tutor_rewards, "decisions": self.decisions, "cycles": self.cycles}


class _HandOverHead:
    """Poses the body with logged motor positions and compares the hand and head sites."""

    def __init__(self, header: RunStarted) -> None:
        import mujoco  # deferred: the body only when poses are computed

        from mhbp.body.model import load_body  # deferred: loads MuJoCo

        body_path = header.config.get("body", {}).get("path", "atlas")
        self.body = load_body(body_path)
        self.mujoco = mujoco
        self.model, self.data = self.body.model, self.body.data
        self.qpos0 = self.data.qpos.copy()
        self.adr = {}
        for j in range(self.model.njnt):
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)
            if name:
                self.adr[name] = int(self.model.jnt_qposadr[j])
        site = mujoco.mjtObj.mjOBJ_SITE
        self.hand = mujoco.mj_name2id(self.model, site, "right_hand")
        self.head = mujoco.mj_name2id(self.model, site, "head")

    def over(self, positions: dict[str, float]) -> bool:
        if self.hand < 0 or self.head < 0:
            return False
        self.data.qpos[:] = self.qpos0
        for name, value in positions.items():
            adr = self.adr.get(name)
            if adr is not None:
                self.data.qpos[adr] = value
        self.mujoco.mj_kinematics(self.model, self.data)
        return float(self.data.site_xpos[self.hand][2]) > float(self.data.site_xpos[self.head][2])


@dataclass
class Curves:
    minutes: list[Minute] = field(default_factory=list)
    counts: Counter = field(default_factory=Counter)
    fingerprint: str = ""
    sim_seconds: float = 0.0

    def rows(self) -> list[dict[str, Any]]:
        return [m.row() for m in self.minutes]


def curves(events: Iterable[Event], *, until_ns: int | None = None) -> Curves:
    """The per-minute curves, event counts and fingerprint of a run's events (those before
    ``until_ns`` only, when given; the header and the run's end are left out of the fingerprint,
    which is over event bodies, so a shorter recording of the same run shares its prefix)."""
    it = iter(events)
    header = next(it)
    if not isinstance(header, RunStarted):
        from mhbp.errors import LogError  # deferred: only on a bad log

        raise LogError("the run's first event is not its header (run_started)")
    poser = _HandOverHead(header)
    out = Curves()
    digest = hashlib.sha256()
    end = 0
    for event in it:
        if until_ns is not None and event.t_ns >= until_ns:
            break
        if isinstance(event, RunEnded):
            end = max(end, event.t_ns)
            continue
        end = max(end, event.t_ns)
        out.counts[event.KIND] += 1
        digest.update(json.dumps(to_dict(event), sort_keys=True, separators=(",", ":")).encode())
        digest.update(b"\n")
        minute = _minute(out.minutes, event.t_ns // MINUTE_NS)
        if isinstance(event, JointStates):
            minute.samples += 1
            minute.over += poser.over(event.positions)
        elif isinstance(event, FeedbackGiven) and event.source == "tutor" and event.value > 0:
            minute.tutor_rewards += 1
        elif isinstance(event, DecisionMade):
            minute.cycles += 1
            minute.decisions += event.outcome == "decide"
    out.fingerprint = digest.hexdigest()
    out.sim_seconds = (until_ns if until_ns is not None else end) / 1e9
    out.counts = Counter(dict(sorted(out.counts.items())))
    return out


def _minute(minutes: list[Minute], index: int) -> Minute:
    while len(minutes) <= index:
        minutes.append(Minute(minute=len(minutes)))
    return minutes[index]


def summary(events: Iterable[Event], *, prefix_minutes: int = 10) -> dict[str, Any]:
    """The golden summary of a long run: counts, fingerprint and curves of the whole run and of
    its first ``prefix_minutes`` (which :func:`prefix` of a shorter recording must equal)."""
    events = list(events)
    whole = curves(events)
    head = events[0]
    return {
        "experiment": head.experiment,
        "seed": head.seed,
        "sim_seconds": round(whole.sim_seconds, 3),
        "events": dict(whole.counts),
        "fingerprint": whole.fingerprint,
        "minutes": whole.rows(),
        "prefix": prefix(events, prefix_minutes),
    }


def prefix(events: Iterable[Event], minutes: int) -> dict[str, Any]:
    """Counts, fingerprint and curves of the events before ``minutes`` simulated minutes."""
    part = curves(events, until_ns=minutes * MINUTE_NS)
    return {"minutes": minutes, "events": dict(part.counts), "fingerprint": part.fingerprint,
            "curves": part.rows()[:minutes]}


def read_summary(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text(encoding="utf-8"))


def plot(rows: list[dict[str, Any]], out: Path, title: str) -> Path:
    """``out`` (PNG): hand over head seconds, tutor rewards and decisions per simulated minute."""
    import matplotlib  # deferred: heavy, only to draw

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # deferred: heavy, only to draw

    x = [r["minute"] for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    series = (("hand_over_head_s", "hand over head (s/min)"), ("tutor_rewards", "tutor rewards / min"),
              ("decisions", "decisions / min"))
    for ax, (key, label) in zip(axes, series):
        ax.plot(x, [r[key] for r in rows], lw=1.2)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("simulated minute")
    axes[0].set_title(title)
    fig.tight_layout()
    tmp = out.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(out)
    return out
