"""The generated Neo4j password is safe to pass to the admin tool as an ``@file`` argument."""

from __future__ import annotations

import re

from mhbp.graphdb.server import new_password


def test_generated_passwords_never_look_like_an_option() -> None:
    # A password the admin tool reads from "@file" that starts with "-" is parsed as an option
    # (exit 64); the old token_urlsafe generator did that once in 64 first starts.
    drawn = {new_password() for _ in range(2000)}
    assert len(drawn) == 2000
    for password in drawn:
        assert re.fullmatch(r"[0-9a-f]{48}", password), password
