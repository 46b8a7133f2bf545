"""The one error hierarchy of mHBP.

Every error a user can cause (bad config, bad log, bad body, unreachable Neo4j,
bad tutor message) is an :class:`MhbpError`. Its message names the bad value,
where it was found, and how to fix it. The CLI turns any ``MhbpError`` into one
line on stderr and a non-zero exit code; anything else is a bug.
"""

from __future__ import annotations

import difflib


class MhbpError(Exception):
    """Base class: a problem the user can fix. ``exit_code`` is the CLI's exit status."""

    exit_code: int = 2

    def __init__(self, message: str, *, hint: str | None = None) -> None:
        self.message = message
        self.hint = hint
        super().__init__(message if hint is None else f"{message} ({hint})")


class ConfigError(MhbpError):
    """A run config or experiment file is malformed: unknown key, wrong type, bad extends chain."""


class RegistryError(MhbpError):
    """An engine, experiment, micro-action or event kind was asked for by a name nobody registered."""


class LogError(MhbpError):
    """An event log cannot be read or written as asked."""


class LogCorruptError(LogError):
    """The bytes of a log are not a valid mHBP MCAP file (bad magic, bad CRC, garbage)."""


class LogVersionError(LogError):
    """An event has an unknown kind or a schema version newer than this package understands."""


class BodyError(MhbpError):
    """An MJCF body cannot be loaded or driven."""


class ViewError(MhbpError):
    """A video, Foxglove export or live view cannot be made as asked (bad size, window, encoder failure)."""


class MicroActionError(MhbpError):
    """A micro-action call is invalid: unknown function or motor, wrong parameter type, non-finite number."""


class GraphError(MhbpError):
    """The Neo4j graph cannot be reached or answered wrongly."""


class Neo4jUnavailableError(GraphError):
    """No Neo4j server answers at the configured URI, or the credentials are wrong."""


class RunLeaseError(GraphError):
    """Another live recording holds the run id (its lease in the graph): two runs would corrupt each other."""


class ServerError(MhbpError):
    """The local Neo4j server could not be installed, started or stopped."""


class OutputError(MhbpError):
    """A file a command writes could not be written (a full disk): nothing partial is left."""


class TutorError(MhbpError):
    """A tutor message was malformed, oversized or unauthenticated, or no recording listens."""


class ReplayMismatchError(MhbpError):
    """A replayed run diverged from its log."""

    exit_code = 1


def did_you_mean(name: str, known: list[str] | tuple[str, ...] | set[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest known name, or ``""``."""
    close = difflib.get_close_matches(name, sorted(known), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""
