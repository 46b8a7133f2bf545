"""``mhbp experiments``: list the thesis experiments and show one resolved config."""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.config import schema
from mhbp.config.fields import field_ranges
from mhbp.config.model import RunConfig
from mhbp.config.experiments import config_diff, list_experiments, load_chain

experiments_app = typer.Typer(
    help=(
        "The thesis experiments (mhbp/experiments/*.toml). Without a subcommand: list them, one line "
        "each (name, the experiment it extends, what it changes)."
    ),
    invoke_without_command=True,
    no_args_is_help=False,
)


@experiments_app.callback()
@one_line_errors
def _list(ctx: typer.Context) -> None:
    """List the experiments: name, parent, one-line summary."""
    if ctx.invoked_subcommand is not None:
        return
    infos = list_experiments()
    if not infos:
        typer.echo("no experiment files in mhbp/experiments/")
        return
    width = max(len(i.name) for i in infos)
    parents = [_parent_text(i.extends, i.revert) for i in infos]
    pwidth = max(len(p) for p in parents)
    for info, parent in zip(infos, parents):
        typer.echo(f"{info.name:<{width}}  {parent:<{pwidth}}  {info.description}")


def _parent_text(extends: str | None, revert: str | None) -> str:
    text = f"extends {extends}" if extends else "root"
    return f"{text}, reverts {revert}" if revert else text


def _toml_value(value: Any) -> str:
    return json.dumps(list(value) if isinstance(value, tuple) else value)


def _range_note(ranges: dict, key: str) -> str:
    return f"  # in {ranges[key]}" if key in ranges else ""


def render_config(config: RunConfig) -> str:
    """The resolved config as TOML text (every section, every key; a numeric key's range as a comment)."""
    lines = [
        f"# resolved config of {config.experiment}",
        f"description = {_toml_value(config.description)}",
        f"thesis_result = {_toml_value(config.thesis_result)}",
    ]
    for name in schema.section_types():
        lines.append(f"\n[{name}]")
        section = getattr(config, name)
        ranges = field_ranges(type(section))
        for key in schema.field_types(name):
            lines.append(f"{key} = {_toml_value(getattr(section, key))}{_range_note(ranges, key)}")
    for engine, settings in config.engines.tables:
        lines.append(f"\n[engines.{engine}]")
        ranges = field_ranges(type(settings))
        for f in dataclasses.fields(settings):
            lines.append(f"{f.name} = {_toml_value(getattr(settings, f.name))}{_range_note(ranges, f.name)}")
    return "\n".join(lines)


@experiments_app.command("show")
@one_line_errors
def show(
    experiment: str = typer.Argument(..., help="An experiment name (e.g. experiment-08) or a path to a .toml file."),
    as_json: bool = typer.Option(False, "--json", help="Print the resolved config as JSON (as in a log header)."),
) -> None:
    """Print an experiment's resolved config and what it changes from its parent."""
    chain = load_chain(experiment)
    info, config = chain[-1]
    if as_json:
        typer.echo(json.dumps(config.to_dict(), indent=2))
        return
    typer.echo(render_config(config))
    typer.echo("")
    if len(chain) == 1:
        diff = config_diff(RunConfig(), config)
        typer.echo(f"# {info.name} extends nothing; differences from the built-in defaults: {len(diff)}")
    else:
        parent = chain[-2][1]
        diff = config_diff(parent, config)
        note = f" (reverts {info.revert})" if info.revert else ""
        typer.echo(f"# changes from {parent.experiment}{note}: {len(diff)}")
    for key, old, new in diff:
        typer.echo(f"#   {key}: {_toml_value(old)} -> {_toml_value(new)}")


def register(app: typer.Typer) -> None:
    """Add ``mhbp experiments`` to the root app."""
    app.add_typer(experiments_app, name="experiments")
