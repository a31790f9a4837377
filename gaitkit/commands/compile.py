"""``gaitkit compile``: a gait lowered to the sequencer's ROM image in one file format."""

import hashlib

import click

from ..options import gait_argument

__all__ = ["command"]


@click.command("compile")
@gait_argument
@click.option("-o", "--out", "--output", "output", required=True, type=click.Path(dir_okay=False),
              help="Image file to write (.hex, .bin, .ihex/.ihx or .json).")
@click.option("--format", "fmt", default=None, metavar="hex|bin|ihex|json",
              show_default="from the output file's suffix", help="Output format.")
@click.option("--depth", type=click.IntRange(min=1, max=1 << 16), default=256, show_default=True,
              help="ROM depth in 16-bit words (256 = one iCE40 4-kbit block RAM).")
@click.option("--rle", is_flag=True, help="Run-length layout: an activation and a repeat count per word.")
def command(gait, output, fmt, depth, rle):
    """Compile GAIT to a ROM image: header, tail, LOOP (0xFFFF), cycle, END (0xFFFE), padded to the depth.

    See docs/rom-format.md for the words and the file formats.
    """
    from gaitkit.gait_compiler import compile_sequence, format_for_path, plain_size, write_image
    from gaitkit.gait_compiler.formats import FORMATS
    from gaitkit.sim.errors import InputError
    from gaitkit.sim.files import read_bytes

    from .. import __version__
    from ..gaits import load_gait

    if fmt is None:
        fmt = format_for_path(output)
    elif fmt not in FORMATS:
        raise InputError(output, "format", f"unknown image format {fmt!r} (known: {', '.join(FORMATS)})")
    sequence = load_gait(gait)
    digest = hashlib.sha256(read_bytes(gait)).hexdigest()
    image = compile_sequence(sequence, depth=depth, rle=rle, source_digest=digest, source=gait)
    write_image(output, image, fmt, version=__version__)
    plain = plain_size(sequence)
    saving = f"; RLE saves {plain - image.used} of the plain layout's {plain} words" if rle else ""
    click.echo(f"wrote {output} ({fmt}): {image.used} of {image.depth} words, loop start {image.loop_start}, "
               f"END at {image.cycle_end}{saving}")
