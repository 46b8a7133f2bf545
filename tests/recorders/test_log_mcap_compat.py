"""A log is a plain MCAP file: readable with the ``mcap`` package alone, every message valid JSON
against the JSON Schema registered for its channel. No project code reads the file here."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

from tests.factories.samples import one_of_each, sample_header, sample_run
from recorders.events import EVENT_TYPES, RunEnded, encode
from recorders.schema import json_schema
from recorders.writer import LogWriter


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    path = tmp_path_factory.mktemp("compat") / "run.mcap"
    header = sample_header()
    events = [header, *sample_run(6, np.random.default_rng(4)), *one_of_each(7_000_000_000)]
    with LogWriter(path, header) as writer:
        for event in events[1:-1]:
            writer.write(event)
        assert isinstance(events[-1], RunEnded)
        writer.close(events[-1])
    return path, events


def test_plain_mcap_reader_sees_header_metadata_and_every_message(log: tuple[Path, list]) -> None:
    path, events = log
    with path.open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        assert (header.profile, header.library) == ("mhbp", "mhbp-recorder/2")
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        copy = metadata["mhbp.run_header"]
        assert copy["run_id"] == events[0].run_id and json.loads(copy["seed"]) == events[0].seed
        assert json.loads(copy["config"]) == events[0].config
        triples = list(reader.iter_messages())
    assert len(triples) == len(events)
    first_schema, first_channel, first = triples[0]
    assert first_channel.topic == "/mhbp/run" and json.loads(first.data)["run_id"] == events[0].run_id
    for (schema, channel, message), event in zip(triples, events, strict=True):
        assert channel.topic == type(event).TOPIC
        assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
        assert message.log_time == message.publish_time == event.t_ns
        assert message.data == encode(event)


def test_every_message_is_valid_against_its_registered_schema(log: tuple[Path, list]) -> None:
    path, events = log
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        triples = list(reader.iter_messages())
    # one schema per kind, registered once, and one channel per kind
    names = [s.name for s in summary.schemas.values()]
    assert len(names) == len(set(names)) == len({e.KIND for e in events}) == len(summary.channels)
    validators = {}
    for schema, channel, message in triples:
        if schema.id not in validators:
            document = json.loads(schema.data)
            jsonschema.Draft202012Validator.check_schema(document)
            validators[schema.id] = jsonschema.Draft202012Validator(document)
        errors = list(validators[schema.id].iter_errors(json.loads(message.data)))
        assert not errors, f"{channel.topic}: {errors[0].message}"
    assert len(validators) == len(EVENT_TYPES)  # the sample run covers every kind


def test_schemas_reject_what_the_types_reject() -> None:
    feedback = jsonschema.Draft202012Validator(json_schema(EVENT_TYPES["feedback_given"]))
    good = json.loads(encode(one_of_each()[3]))
    assert feedback.is_valid(good)
    assert not feedback.is_valid({**good, "value": "high"})  # a string where a number belongs
    assert not feedback.is_valid({k: v for k, v in good.items() if k != "reward_id"})  # required field
    assert not feedback.is_valid({**good, "extra": 1})  # unknown field
    assert not feedback.is_valid({**good, "v": 2})  # another version
    decision = jsonschema.Draft202012Validator(json_schema(EVENT_TYPES["decision_made"]))
    made = json.loads(encode(one_of_each()[5]))
    assert decision.is_valid(made) and decision.is_valid({**made, "chosen": None})
    made["candidates"][0]["node_ids"] = ["4"]  # ids are integers
    assert not decision.is_valid(made)


def test_stream_reader_with_crc_validation_reads_the_whole_file(log: tuple[Path, list]) -> None:
    path, events = log
    with path.open("rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)
    messages = [r for r in records if type(r).__name__ == "Message"]
    assert [m.sequence for m in messages] == list(range(len(events)))
    assert type(records[-1]).__name__ == "Footer"
