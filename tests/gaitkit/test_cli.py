import json
import subprocess
import sys
from pathlib import Path

from tests.cli import GAITS, ROOT, gaitkit


def test_help_lists_commands():
    result = gaitkit("--help")
    assert result.returncode == 0
    assert "simulate" in result.stdout and "compare" in result.stdout


def test_help_does_not_import_heavy_packages():
    code = ("import sys; from gaitkit.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('numpy', 'amaranth', 'mujoco', 'matplotlib') if m in sys.modules]\n"
            "print(heavy, file=sys.stderr)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert result.stderr.strip().splitlines()[-1] == "[]"


def test_simulate_json():
    result = gaitkit("simulate", GAITS / "tripod.json", "--activations", 300, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    from gaitkit.sim.model import distance, subunits_to_cm
    from gaitkit.sim.robot import default_robot
    from gaitkit.sim.sequence import load_sequence

    assert data["distance_cm"] == subunits_to_cm(distance(default_robot(), load_sequence(GAITS / "tripod.json")))
    assert len(data["steps"]) == 300
    assert data["steps"][0]["grounded"] == ["L1", "R2", "L3"]
    assert data["robot"]["sha256"]


def test_simulate_text():
    result = gaitkit("simulate", GAITS / "wave.json", "--activations", 21)
    assert result.returncode == 0
    assert "distance:" in result.stdout.splitlines()[-1]


def test_compare_ranks_gaits():
    result = gaitkit("compare", *sorted(GAITS.glob("*.json")))
    assert result.returncode == 0
    lines = [line for line in result.stdout.splitlines() if line.startswith(str(GAITS))]
    assert Path(lines[0].split()[0]).name == "tripod.json"


def test_bad_gait_file_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2, 3]")
    result = gaitkit("simulate", bad)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert str(bad) in result.stderr and "-1" in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_robot_one_line_exit_2(tmp_path):
    robot = tmp_path / "r.toml"
    robot.write_text((ROOT / "robots" / "servobot.toml").read_text().replace("max_back = 300", "max_back = -3"))
    result = gaitkit("simulate", GAITS / "tripod.json", "--robot", robot)
    assert result.returncode == 2
    assert "max_back" in result.stderr and str(robot) in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_option_exit_2():
    result = gaitkit("simulate", GAITS / "tripod.json", "--activations", 0)
    assert result.returncode == 2



def test_usage_errors_are_one_line_exit_2():
    for args in (("simulate",), ("simulate", GAITS / "tripod.json", "--bogus"), ("build", GAITS / "tripod.json",
                                                                                 "--board", "nope", "-o", "x")):
        result = gaitkit(*args)
        assert result.returncode == 2
        assert result.stderr.strip().count("\n") == 0 and ": error: " in result.stderr, result.stderr


def test_an_unmapped_os_error_on_a_named_file_is_one_line_exit_2():
    # The safety net behind the readers and writers (issue 16): a raw OSError naming a file is bad input.
    import errno

    from gaitkit.cli import EXIT_BAD_INPUT, _exit_code

    exc = OSError(errno.ENOSPC, "No space left on device", "out/x.vcd")
    assert _exit_code(exc) == (EXIT_BAD_INPUT, "out/x.vcd: No space left on device")
    assert _exit_code(OSError("no file named")) is None


def test_commands_are_listed_in_pipeline_order():
    from gaitkit.cli import COMMANDS

    listed = [line.split()[0] for line in gaitkit("--help").stdout.split("Commands:")[1].split("Exit status")[0]
              .splitlines() if line.strip() and line.startswith("  ") and not line.startswith("   ")]
    assert listed == list(COMMANDS)
    assert listed.index("evolve") < listed.index("compile") < listed.index("verify") < listed.index("report")


def test_every_command_has_an_example_and_the_exit_statuses_that_parse():
    """Each command's --help ends with one example (which parses: its options exist, its arguments are as
    many as the command takes) and the exit statuses; every command that writes takes -o/--out."""
    import shlex

    import click

    from gaitkit.cli import COMMANDS, EXAMPLES, cli

    assert set(EXAMPLES) == set(COMMANDS)
    for name in COMMANDS:
        command = cli.get_command(None, name)
        text = gaitkit(name, "--help").stdout
        assert f"Example:\n    {EXAMPLES[name]}\n" in text and "Exit status:" in text, name
        words = shlex.split(EXAMPLES[name])
        assert words[:2] == ["gaitkit", name]
        ctx = click.Context(command, info_name=name)
        values, positional, _ = command.make_parser(ctx).parse_args(words[2:])
        arguments = [p for p in command.params if isinstance(p, click.Argument)]
        if not any(p.nargs == -1 for p in arguments):
            assert len(positional) == 0, (name, positional)
            assert all(values.get(p.name) is not None for p in arguments), name
        options = {opt for p in command.params for opt in p.opts}
        if options & {"--out", "--output"}:
            assert {"-o", "--out"} <= options, name


def test_defaults_are_shown_one_way_in_every_help():
    """Every option that has a default shows it as click's ``[default: ...]`` (a computed one described in
    words, e.g. ``[default: the bundled nominal ServoBot]``), never in the help's prose."""
    import click

    from gaitkit.cli import COMMANDS, cli

    for name in COMMANDS:
        command = cli.get_command(None, name)
        text = gaitkit(name, "--help").stdout
        assert "(default" not in text and "Default:" not in text, name
        for param in command.params:
            if isinstance(param, click.Option) and not param.is_flag and not param.required \
                    and param.default is not None \
                    and not param.hidden and param.name != "help":
                assert param.show_default, (name, param.name)
