"""Both memory backends record byte-identical logs of every shipped experiment."""

from __future__ import annotations

import pytest

from mhbp.engines.memory.inproc import InProcessMemory
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.replay.shipped import SEED, SHIPPED
from mhbp.run.record import record, resolve_config
from recorders.events import DecisionMade
from recorders.reader import open_log

DECIDING = ("experiment-08", "experiment-09", "experiment-11")
"""Experiments with cycles with candidate paths within 30 s (experiment 5 has none, as the thesis's fig. 44;
experiment 10, with only the right arm's micro-actions, finds its first one near the end of its minute)."""


@pytest.mark.parametrize("name", list(SHIPPED))
def test_inproc_and_neo4j_memories_record_the_same_bytes(name, tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id,
                                                        monkeypatch) -> None:
    seconds = min(SHIPPED[name], 30.0 if name in DECIDING else 8.0)
    asked = {"inproc": 0, "neo4j": 0}
    for kind, cls in (("inproc", InProcessMemory), ("neo4j", Neo4jMemory)):
        monkeypatch.setattr(cls, "decision_inputs", _counting(cls.decision_inputs, asked, kind))
    blobs = {}
    for memory in ("inproc", "neo4j"):
        config = resolve_config(name, sim_seconds=seconds, tutor="scripted", memory=memory)
        out = tmp_path / f"{memory}.mcap"
        result = record(config, SEED, out=out, driver=neo4j_driver, database=neo4j_settings.database,
                        handle_sigint=False, run_id=run_id)
        cleanup.append(result.header.run_id)
        assert result.completed
        blobs[memory] = out.read_bytes()
    assert len(blobs["inproc"]) > 1000
    assert asked["inproc"] > 0 and asked["inproc"] == asked["neo4j"], "each recording read its own backend"
    assert blobs["inproc"] == blobs["neo4j"]
    if name in DECIDING:
        made = [e for e in open_log(tmp_path / "inproc.mcap").events() if isinstance(e, DecisionMade)]
        assert any(m.candidates for m in made), "the run should have cycles with candidate paths"


def _counting(method, asked: dict[str, int], kind: str):
    def counted(self, request):
        asked[kind] += 1
        return method(self, request)

    return counted
