"""Same seed ⇒ byte-identical log; a difference is reported at its first event (``mhbp.compare``)."""

from __future__ import annotations

import dataclasses


from mhbp.replay.compare import first_difference
from mhbp.run.record import record, resolve_config
from recorders.events import MacroActionCreated, MicroActionExecuted, MicroCall, RunEnded
from recorders.reader import read_events



def test_same_seed_same_bytes_other_seed_first_difference(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("experiment-11", sim_seconds=8)
    paths = {}
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        paths[name] = tmp_path / f"{name}.mcap"
        result = record(config, seed, out=paths[name], driver=neo4j_driver, database=neo4j_settings.database,
                        run_id=f"{run_id}-{seed}")
        cleanup.append(result.header.run_id)
    assert paths["a"].read_bytes() == paths["b"].read_bytes()
    a, _ = read_events(paths["a"])
    b, _ = read_events(paths["b"])
    c, _ = read_events(paths["c"])
    assert first_difference(a, b) is None
    diff = first_difference(a, c)
    assert diff is not None and diff.index == 0 and diff.field in ("run_id", "seed"), "the header differs first"
    body_a, body_c = a[1:], c[1:]
    later = first_difference(body_a, body_c)
    assert later is not None, "another seed behaves differently"
    assert a[1 + later.index] != c[1 + later.index]
    assert all(x == y for x, y in zip(body_a[: later.index], body_c[: later.index], strict=True))


def test_a_deliberate_change_is_found_at_its_index(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=6)
    out = tmp_path / "x.mcap"
    cleanup.append(record(config, 1, out=out, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id).header.run_id)
    events, _ = read_events(out)
    k = next(i for i, e in enumerate(events) if isinstance(e, MicroActionExecuted))
    changed = list(events)
    changed[k] = dataclasses.replace(events[k], index=events[k].index + 1)
    diff = first_difference(events, changed)
    assert (diff.index, diff.kind, diff.field) == (k, "micro_action_executed", "index")
    assert first_difference(events, events[:-1]).index == len(events) - 1
    assert first_difference(events[:-1], events).field == "<length>"


def test_first_difference_names_nested_fields_and_kinds() -> None:
    call = MicroCall("function_0002", {"motor": "RArmShx", "position": 0.5})
    a = [MacroActionCreated(t_ns=1, action_id=1, engine="babbling", calls=(call, call))]
    b = [MacroActionCreated(t_ns=1, action_id=1, engine="babbling", calls=(call, dataclasses.replace(call, params={"motor": "RArmShx", "position": 0.75})))]
    diff = first_difference(a, b)
    assert (diff.index, diff.field, diff.a, diff.b) == (0, "calls[1].params.position", 0.5, 0.75)
    assert "calls[1].params.position" in diff.describe()
    kind = first_difference(a, [RunEnded(t_ns=1, reason="completed")])
    assert (kind.field, kind.a, kind.b) == ("kind", "macro_action_created", "run_ended")
    shorter = first_difference(a, a + a)
    assert (shorter.index, shorter.field) == (1, "<length>")
    missing = first_difference(a, [dataclasses.replace(a[0], calls=(call,))])
    assert missing.field == "calls[1]" and missing.b == "<absent>"
    assert first_difference([], []) is None
