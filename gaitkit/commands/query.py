"""``gaitkit query``: ask the controller on a serial line what it plays."""

import click

from .upload import port_options

__all__ = ["command"]


@click.command("query")
@click.option("--port", required=True, help="Serial port of the board, or the PATH of a gaitkit sim-board.")
@port_options
def command(port, timeout, baud):
    """Print the running image's length and CRC, whether it is held, and the counts of accepted and
    rejected frames (docs/download.md). Exit status 4 if the board does not answer."""
    from gaitkit.hdl.link import Link

    with Link(port, baud, timeout) as link:
        status = link.query()
    click.echo(f"{port}: {status.line()}")
