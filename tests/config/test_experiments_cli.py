"""``mhbp experiments`` and ``mhbp experiments show`` through the real CLI app."""

from __future__ import annotations


from tests.harness import invoke


def test_list_has_one_line_per_experiment() -> None:
    result = invoke("experiments")
    assert result.code == 0, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 12
    assert lines[0].startswith("baseline") and "root" in lines[0]
    assert lines[8].startswith("experiment-08") and "extends experiment-07" in lines[8]
    assert "reverts experiment-05" in lines[6]


def test_show_prints_resolved_config_and_diff() -> None:
    result = invoke("experiments", "show", "experiment-08")
    assert result.code == 0, result.output
    out = result.output
    assert "[decision]" in out and "max_hops = 50" in out and 'sequence_rel = "SpecificSEQUENCE"' in out
    assert "# changes from experiment-07: 3" in out
    assert "micro_actions.f0007_keeps_position: false -> true" in out
    assert "decision.perceive_when_undecided: false -> true" in out


def test_show_json_is_the_header_form() -> None:
    import json

    result = invoke("experiments", "show", "experiment-09", "--json")
    assert result.code == 0
    assert json.loads(result.output)["pain"]["painless_reward"] == 0.5


def test_show_unknown_name_fails_with_suggestion() -> None:
    result = invoke("experiments", "show", "experimnt-08")
    assert result.code == 2 and "did you mean 'experiment-08'" in result.one_error_line()
