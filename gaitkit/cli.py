"""The ``gaitkit`` command: a click group whose commands load lazily, and the one place where
exceptions become exit codes."""

import importlib
import os
import sys

import click

from . import __version__

__all__ = ["EXIT_BAD_INPUT", "EXIT_DEVICE", "EXIT_INTERRUPTED", "EXIT_MISMATCH", "EXIT_TOOL_FAILED", "main"]

EXIT_MISMATCH = 1
EXIT_BAD_INPUT = 2
EXIT_TOOL_FAILED = 3
EXIT_DEVICE = 4
EXIT_INTERRUPTED = 130

#: name -> (module, one-line help), in the pipeline's order (as ``--help`` lists them). Modules import numpy,
#: amaranth and friends; ``--help`` must not.
COMMANDS = {
    "evolve": ("gaitkit.commands.evolve", "Evolve a gait with the Cyclic Genetic Algorithm."),
    "experiment": ("gaitkit.commands.experiment", "Run the paper's five-population experiment on the model."),
    "sweep": ("gaitkit.commands.sweep", "Run a grid of evolve runs (robots, seeds, settings) on Dask."),
    "simulate": ("gaitkit.commands.simulate", "Run a gait on the leg-state model and print its distance."),
    "compare": ("gaitkit.commands.compare", "Print distances and both tripod verdicts for several gaits."),
    "show": ("gaitkit.commands.show", "Draw a gait's stance diagram; print its metrics and tripod verdicts."),
    "expand": ("gaitkit.commands.expand", "Print a chromosome file's expanded activation sequence."),
    "trace": ("gaitkit.commands.trace", "Print the model's predicted servo pulse widths per PWM frame."),
    "compile": ("gaitkit.commands.compile", "Compile a gait to the sequencer's ROM image."),
    "decode": ("gaitkit.commands.decode", "Print the activation stream a ROM image plays."),
    "hdl-sim": ("gaitkit.commands.hdl_sim", "Simulate the HDL controller and check it against the model."),
    "verilog": ("gaitkit.commands.verilog", "Write a gait's controller as Verilog for synthesis."),
    "verify": ("gaitkit.commands.verify", "Verify the Verilog at the real clock in CXXRTL against the model."),
    "build": ("gaitkit.commands.build", "Build a bitstream for an iCEBreaker or iCEstick and report it."),
    "upload": ("gaitkit.commands.upload", "Send a gait to the running controller over its serial line."),
    "query": ("gaitkit.commands.query", "Ask the controller on a serial line what it plays."),
    "sim-board": ("gaitkit.commands.sim_board", "Simulate a board in CXXRTL with its serial line on a pty."),
    "export": ("gaitkit.commands.export", "Write a gait for an SSC-32 or Maestro servo controller, or stream it."),
    "physics": ("gaitkit.commands.physics", "Run a gait in physics (MuJoCo stand-in for the robot)."),
    "physics-compare": ("gaitkit.commands.physics_compare",
                        "Run an experiment's snapshot gaits in physics; correlate with the model."),
    "calibrate": ("gaitkit.commands.calibrate", "Fit the model's rates to walks measured on the robot."),
    "report": ("gaitkit.commands.report", "Write an HTML report of an evolve or experiment directory."),
}


#: name -> one example, shown under each command's help with the exit statuses.
EXAMPLES = {
    "evolve": "gaitkit evolve --seed 1 -o runs/seed1",
    "experiment": "gaitkit experiment paper --seed 0 -o runs/paper",
    "sweep": "gaitkit sweep sweep.toml -o runs/sweep",
    "simulate": "gaitkit simulate examples/gaits/tripod.json --activations 300",
    "compare": "gaitkit compare runs/seed1/best.json examples/gaits/*.json",
    "show": "gaitkit show runs/seed1/best.json",
    "expand": "gaitkit expand runs/seed1/best.json --hex",
    "trace": "gaitkit trace examples/gaits/tripod.json --activations 3",
    "compile": "gaitkit compile runs/seed1/best.json -o gait.hex",
    "decode": "gaitkit decode gait.hex",
    "hdl-sim": "gaitkit hdl-sim runs/seed1/best.json --activations 10",
    "verilog": "gaitkit verilog runs/seed1/best.json -o gait_top.v",
    "verify": "gaitkit verify runs/seed1/best.json --activations 50",
    "build": "gaitkit build runs/seed1/best.json --board icestick -o build/icestick",
    "upload": "gaitkit upload runs/seed1/best.json --port /dev/ttyUSB1",
    "query": "gaitkit query --port /dev/ttyUSB1",
    "sim-board": "gaitkit sim-board --link /tmp/board",
    "export": "gaitkit export runs/seed1/best.json --to maestro -o gait.txt",
    "physics": "gaitkit physics runs/seed1/best.json",
    "physics-compare": "gaitkit physics-compare --families all --seed 0 -o heldout.json",
    "calibrate": "gaitkit calibrate --robot robots/servobot.toml --measurements walks.csv -o fitted.toml",
    "report": "gaitkit report runs/seed1",
}


class LazyGroup(click.Group):
    """A group that imports a command's module only when that command runs."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, _ = COMMANDS[name]
        command = importlib.import_module(module).command
        command.epilog = f"\b\nExample:\n  {EXAMPLES[name]}\n\n{EPILOG}"
        return command

    def format_commands(self, ctx, formatter):
        rows = [(name, COMMANDS[name][1]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


#: The exit statuses, as ``--help`` lists them (\b keeps click from rewrapping the lines).
EPILOG = f"""\b
Exit status:
  0    success
  {EXIT_MISMATCH}    mismatch: two implementations that must agree did not (e.g. the HDL and the model)
  {EXIT_BAD_INPUT}    bad input: one line names the file or option, the field and the problem
  {EXIT_TOOL_FAILED}    tool failure: an external tool (Yosys, nextpnr, a C++ compiler) is missing or failed
  {EXIT_DEVICE}    device: the board on the serial port did not answer, or refused the frame (NAK)
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C); evolve keeps a checkpoint: gaitkit evolve --resume DIR"""


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]}, epilog=EPILOG)
@click.version_option(__version__, prog_name="gaitkit")
def cli():
    """Evolve hexapod gaits with a Cyclic Genetic Algorithm, compile them to a ROM image, and verify
    the FPGA controller that plays them against the leg-state model."""


def _exit_code(exc):
    """Map an exception to (exit code, message), or None to let it propagate."""
    from gaitkit.sim.errors import DeviceError, InputError, MismatchError, ToolchainError

    if isinstance(exc, InputError):
        return EXIT_BAD_INPUT, exc.line()
    if isinstance(exc, MismatchError):
        return EXIT_MISMATCH, str(exc)
    if isinstance(exc, ToolchainError):
        return EXIT_TOOL_FAILED, str(exc)
    if isinstance(exc, DeviceError):
        return EXIT_DEVICE, str(exc)
    if isinstance(exc, OSError) and exc.filename is not None:
        # A file the user named that no reader or writer turned into an InputError: still one line, bad input.
        return EXIT_BAD_INPUT, f"{exc.filename}: {exc.strerror or exc}"
    return None


def _silence_stdout():
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass        # not a real file (captured in-process): nothing to flush at exit


def main(argv=None):
    """Entry point: run the CLI and turn known failures into one line and an exit code."""
    try:
        cli.main(args=argv, prog_name="gaitkit", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.UsageError as exc:
        # One line, like every other bad input: the command and what is wrong (``--help`` has the rest).
        command = exc.ctx.command_path if exc.ctx is not None else "gaitkit"
        message = " ".join(exc.format_message().split())      # click's "Choose from:" spans lines
        click.echo(f"{command}: error: {message}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.Abort:
        click.echo("gaitkit: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except KeyboardInterrupt:
        click.echo("gaitkit: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except OSError as exc:
        if exc.filename is not None:
            mapped = _exit_code(exc)
            click.echo(f"gaitkit: error: {mapped[1]}", err=True)
            sys.exit(mapped[0])
        # No file named: the output stream itself failed (a closed pipe, a full disk behind stdout). Nothing
        # more can go there; point it at /dev/null so the interpreter's final flush does not fail again.
        _silence_stdout()
        if isinstance(exc, BrokenPipeError):
            sys.exit(EXIT_BAD_INPUT)
        click.echo(f"gaitkit: error: cannot write the output: {exc.strerror or exc}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except Exception as exc:
        mapped = _exit_code(exc)
        if mapped is None:
            raise
        code, message = mapped
        click.echo(f"gaitkit: error: {message}", err=True)
        sys.exit(code)
    sys.exit(0)
