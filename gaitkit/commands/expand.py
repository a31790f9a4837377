"""``gaitkit expand``: a chromosome file's expanded activation sequence."""

import json

import click

__all__ = ["command"]


@click.command("expand")
@click.argument("chromosome", type=click.Path(dir_okay=False))
@click.option("--hex", "as_hex", is_flag=True, help="Print activations as \"0x...\" strings.")
def command(chromosome, as_hex):
    """Print CHROMOSOME's activation sequence as a JSON list, with -1 between the tail and the cycle.

    The inhibitors, then the coordinators are applied to each gene's activation, which is then repeated
    as often as the gene says (docs/cga.md).
    """
    from gaitkit.cga.chromosome import load_chromosome
    from gaitkit.cga.expansion import expand

    marked = expand(load_chromosome(chromosome)).marked()
    if as_hex:
        marked = [f"0x{a:03X}" if a >= 0 else a for a in marked]
    click.echo(json.dumps(marked))
