"""Reading a Foxglove MCAP back with the plain ``mcap`` package, decoding every message with its own schema."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader


def protobuf_class(schema_name: str, descriptor_set: bytes) -> Any:
    """The message class a protobuf schema (a serialized FileDescriptorSet) defines for ``schema_name``."""
    files = descriptor_pb2.FileDescriptorSet.FromString(descriptor_set)
    pool = descriptor_pool.DescriptorPool()
    for proto in files.file:
        pool.Add(proto)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def read_messages(path: Path) -> tuple[dict[str, tuple[Any, Any]], list[tuple[str, int, Any]]]:
    """``({topic: (schema, channel)}, [(topic, log_time, decoded message)])`` — every channel of the
    summary, even one without messages; a message that does not decode with its channel's schema raises."""
    import jsonschema

    channels: dict[str, tuple[Any, Any]] = {}
    decoded: list[tuple[str, int, Any]] = []
    classes: dict[int, Any] = {}
    validators: dict[int, Any] = {}
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, f"{path} has no summary section"
        for channel in summary.channels.values():
            channels[channel.topic] = (summary.schemas[channel.schema_id], channel)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert channels[channel.topic] == (schema, channel)
            if schema.encoding == "protobuf":
                assert channel.message_encoding == "protobuf"
                cls = classes.setdefault(schema.id, protobuf_class(schema.name, schema.data))
                msg = cls.FromString(message.data)
                assert msg.SerializeToString() == message.data, f"{channel.topic}: bytes beyond the schema"
            elif schema.encoding == "jsonschema":
                assert channel.message_encoding == "json"
                validator = validators.setdefault(schema.id, jsonschema.Draft202012Validator(json.loads(schema.data)))
                msg = json.loads(message.data)
                validator.validate(msg)
            else:
                raise AssertionError(f"{channel.topic}: schema encoding {schema.encoding!r}")
            decoded.append((channel.topic, message.log_time, msg))
    return channels, decoded
