"""The README's commands, as written: every `gaitkit` line parses and names files that exist (in the repository
or made by a README line before it), every `make` line names a Makefile target, and the quick ones run.

Which lines run here: those of :data:`RUN` (seconds each; their outputs go to a scratch folder). The others
(evolve runs, bitstream builds, sweeps, calibrations: minutes) are exercised end to end by their own tests;
here they are parsed, so an option renamed or a file moved in the README fails."""

import glob
import re
import shlex

import click
import pytest

from tests.cli import ROOT, gaitkit

#: Commands run for real when their input files exist.
RUN = {"--help", "simulate", "compare", "show", "compile", "decode", "trace", "physics"}
#: What the README's make targets write (the Makefile's OUT, IMAGE_DIR and BITSTREAM_DIR defaults).
MAKES = {"run": "build/run", "bitstream-image": "build/image", "verilog": "build", "bitstream": "build"}


def readme_lines():
    """Every command line of the README's shell blocks, comments dropped."""
    text = (ROOT / "README.md").read_text()
    lines = []
    for block in re.findall(r"```(?:sh|bash)\n(.*?)```", text, re.S):
        for line in block.splitlines():
            command = line.split("  #")[0].strip()
            if command and not command.startswith("#"):
                lines.append(command)
    return lines


def _outputs(command, args):
    """Files and folders a command writes (its -o/--out/--png value)."""
    names = {"-o", "--out", "--output", "--png", "--svg", "--report"}
    return {args[i + 1] for i, a in enumerate(args[:-1]) if a in names}


def _inputs(command, args):
    """Its arguments that are paths inside the repository (what it reads)."""
    paths = [a for a in args if not a.startswith("-") and ("/" in a or a.endswith((".json", ".toml", ".csv")))]
    outputs = _outputs(command, args)
    return [p for p in paths if p not in outputs and not p.startswith(("tcp://", "/"))]


def test_the_readme_has_the_pipelines_commands():
    lines = readme_lines()
    assert lines[:2] == ["make run", "make test"]
    assert sum(line.startswith(".venv/bin/gaitkit ") for line in lines) >= 25


def test_every_readme_command_parses_and_names_existing_files(tmp_path):
    from gaitkit.cli import cli

    makefile = (ROOT / "Makefile").read_text()
    made = set()
    for line in readme_lines():
        words = shlex.split(line)
        if words[0] == "make":
            assert re.search(rf"^{re.escape(words[1])}:", makefile, re.M), line
            made |= {MAKES[words[1]]} if words[1] in MAKES else set()
            continue
        assert words[0] == ".venv/bin/gaitkit", line
        args = [a for word in words[1:] for a in (sorted(glob.glob(word, root_dir=ROOT)) or [word])]
        if args[0] == "--help":
            continue
        command = cli.get_command(None, args[0])
        assert command is not None, line
        ctx = click.Context(command, info_name=args[0])
        command.make_parser(ctx).parse_args(args[1:])     # raises on an unknown option or a missing value
        for path in _inputs(args[0], args[1:]):
            produced = any(path == m or path.startswith(m.rstrip("/") + "/") for m in made)
            assert produced or (ROOT / path).exists(), f"{line}: {path} neither exists nor is made earlier"
        made |= _outputs(args[0], args[1:])


@pytest.mark.parametrize("line", [line for line in readme_lines() if line.startswith(".venv/bin/gaitkit ")
                                  and shlex.split(line)[1] in RUN])
def test_quick_readme_commands_run(line, tmp_path):
    words = shlex.split(line)[1:]
    args = [a for word in words for a in (sorted(glob.glob(word, root_dir=ROOT)) or [word])]
    for path in _inputs(args[0], args[1:]):
        if not (ROOT / path).exists():
            pytest.skip(f"{path} is made by a slow README command")
    # Outputs (build/...) go to a scratch folder, not into the working tree; inputs are the repository's.
    outputs = _outputs(args[0], args[1:])
    result = gaitkit(*[str(tmp_path / a) if a in outputs else a for a in args])
    assert result.returncode == 0, (line, result.stderr)
    for output in outputs:
        assert (tmp_path / output).exists(), (line, output)
