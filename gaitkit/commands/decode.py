"""``gaitkit decode``: the activation stream the sequencer plays from a ROM image."""

import json

import click

from ..options import MAX_COUNT

__all__ = ["command"]


@click.command("decode")
@click.argument("image_path", metavar="IMAGE", type=click.Path(dir_okay=False))
@click.option("--count", type=click.IntRange(min=0, max=MAX_COUNT), default=None,
              show_default="the tail and two passes of the cycle", help="Activations to play.")
@click.option("--format", "fmt", default=None, metavar="hex|bin|ihex|json",
              show_default="from the suffix, else the content", help="Image format.")
@click.option("--json", "as_json", is_flag=True, help="Print the image's geometry and the stream as JSON.")
def command(image_path, count, fmt, as_json):
    """Play IMAGE as the sequencer does (tail once, then the cycle forever) and print one activation a line."""
    from gaitkit.gait_compiler import decode, play, read_image

    image, fmt = read_image(image_path, fmt)
    sequence = decode(image.words, image_path)
    if count is None:
        count = len(sequence.tail) + 2 * len(sequence.cycle)
    stream = play(image, count)
    if not as_json:
        click.echo("".join(f"0x{a:03X}\n" for a in stream), nl=False)
        return
    click.echo(json.dumps({
        "image": str(image_path),
        "format": fmt,
        "rle": image.rle,
        "depth": image.depth,
        "used": image.used,
        "loop_start": image.loop_start,
        "cycle_end": image.cycle_end,
        "source_digest": image.source_digest,
        "sequence": [f"0x{a:03X}" if a >= 0 else a for a in sequence.marked()],
        "count": count,
        "activations": [f"0x{a:03X}" for a in stream],
    }, indent=2))
