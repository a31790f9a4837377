"""``gaitkit expand``: a chromosome file's expanded activation sequence."""

import json

import click

__all__ = ["command"]


@click.command("expand")
@click.argument("chromosome", type=click.Path(dir_okay=False))
@click.option("--hex", "as_hex", is_flag=True, help="Print activations as \"0x...\" strings.")
def command(chromosome, as_hex):
    """Print CHROMOSOME's activation sequence as a JSON list, with -1 between the tail and the cycle.
    CHROMOSOME is a chromosome file or an evolve result (its best chromosome, e.g. best.json).

    The inhibitors, then the coordinators are applied to each gene's activation, which is then repeated
    as often as the gene says (docs/cga.md).
    """
    from gaitkit.cga.chromosome import parse_chromosome
    from gaitkit.cga.expansion import expand
    from gaitkit.gaits import read_json
    from gaitkit.runs import check_sealed

    data = read_json(chromosome)
    if isinstance(data, dict) and data.get("format") == "gaitkit-evolve-result":
        # The result's own chromosome, expanded afresh (not its stored "expanded"): an edited sealed result
        # is refused, as everywhere a result is read.
        check_sealed(data, chromosome, (1, 2), unsealed=True)
        parsed = parse_chromosome(data.get("chromosome"), f"{chromosome}: chromosome")
    else:
        parsed = parse_chromosome(data, str(chromosome))
    marked = expand(parsed).marked()
    if as_hex:
        marked = [f"0x{a:03X}" if a >= 0 else a for a in marked]
    click.echo(json.dumps(marked))
