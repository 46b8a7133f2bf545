"""Without the optional extra the deep-RL agents are refused in one line that says how to install it
(the extra is hidden from the import system here, whether or not it is installed)."""

from __future__ import annotations

import sys

import pytest

from mhbp.errors import ConfigError
from mhbp.gym import sb3


@pytest.mark.parametrize("module", ["stable_baselines3", "torch"])
def test_a_missing_extra_is_one_line_naming_the_install(module: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, module, None)  # import now fails as if it were not installed
    with pytest.raises(ConfigError) as info:
        sb3.require_sb3()
    text = str(info.value)
    assert "the deep-RL agents need Stable-Baselines3 and torch" in text and "pip install 'mhbp[rl]'" in text
    assert "\n" not in text


def test_a_run_s_seed_beyond_32_bits_is_folded_for_sb3() -> None:
    assert sb3.sb3_seed(7) == 7 and sb3.sb3_seed(2**32 + 7) == 7 and sb3.sb3_seed(2**63 - 1) == 2**32 - 1
