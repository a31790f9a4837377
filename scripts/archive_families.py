"""Keep the physics of the held-out gait families in the repository, so model changes are judged in seconds.

Physics does not depend on the model, and a set of 96 gaits takes about 47 s in it on this machine; the model
takes a fraction of a second. This writes ``tests/data/families/SEED.json``: for each gait its family,
robot variant, tail and cycle, and what physics measured (distance, drift, heading, in 300 activations),
with the MJCF digest of each robot variant and the MuJoCo version that produced them. ``scripts/
model_figures.py`` reads the archive; ``tests/sim/physics/test_archive.py`` replays some of its gaits in
physics and fails when the physics has changed since (then run this again).

    .venv/bin/python scripts/archive_families.py SEED [SEED ...] [--robots nominal,half-rate-R2,...]
    .venv/bin/python scripts/archive_families.py --from-json FILE.json [...]   (scripts/heldout.py --out files)

Each seed's physics runs once per robot variant (or comes from FILE.json, whose gaits must be those the
families generate from its seed today, and whose physics is checked on two of them).
"""

import argparse
import json
import os
import sys
from pathlib import Path

from gaitkit.sim.physics.archive import archive_document, hex_words
from gaitkit.sim.physics.families import FAMILIES, ROBOT_VARIANTS, generate, robot_variants
from gaitkit.sim.physics.simulate import simulate
from gaitkit.sim.robot import default_robot

ARCHIVE = Path(__file__).resolve().parent.parent / "tests" / "data" / "families"
ACTIVATIONS = 300
COUNT = 12


def _write(path, document):
    # Temporary file and rename: an interrupted run leaves the old archive, never half of a new one.
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".json.tmp")
    temporary.write_text(json.dumps(document, indent=0, separators=(",", ":")) + "\n")
    os.replace(temporary, path)


def _gaits(seed):
    return [(f, i, s) for f in FAMILIES for i, s in enumerate(generate(f, seed, COUNT))]


def archive_seed(seed, robots):
    """Run the families of ``seed`` in physics on each of ``robots``; returns the archive document."""
    variants = robot_variants(default_robot())
    gaits, rows = _gaits(seed), []
    for name in robots:
        results = simulate(variants[name], [s for *_, s in gaits], ACTIVATIONS)
        rows += [(f, i, name, s, r.as_dict()) for (f, i, s), r in zip(gaits, results, strict=True)]
    return archive_document(seed, COUNT, ACTIVATIONS, {n: variants[n] for n in robots}, rows)


def archive_json(path):
    """The archive document of a ``scripts/heldout.py --out`` file, after checking its gaits and physics."""
    data = json.loads(Path(path).read_text())
    seed = data["seed"]
    if data["count"] != COUNT or data["activations"] != ACTIVATIONS:
        sys.exit(f"{path}: count/activations must be {COUNT}/{ACTIVATIONS}")
    expected = {(f, i): s for f, i, s in _gaits(seed)}
    rows = []
    for g in data["gaits"]:
        sequence = expected.get((g["family"], g["index"]))
        if sequence is None or hex_words(sequence.tail) != g["tail"] or hex_words(sequence.cycle) != g["cycle"]:
            sys.exit(f"{path}: {g['robot']} {g['family']} #{g['index']} is not the gait the family generates now")
        rows.append((g["family"], g["index"], g["robot"], sequence, g["physics"]))
    # The physics of two gaits per robot again: the file must be of today's physics.
    variants = robot_variants(default_robot())
    robots = list(dict.fromkeys(row[2] for row in rows))
    for name in robots:
        sample = [row for row in rows if row[2] == name][::47][:2]
        for (f, i, _, _seq, was), now in zip(sample, simulate(variants[name], [r[3] for r in sample], ACTIVATIONS),
                                          strict=True):
            if abs(now.distance_cm - was["distance_cm"]) > 1e-5:
                sys.exit(f"{path}: {name} {f} #{i} walks {now.distance_cm:.6f} cm in physics now, "
                         f"{was['distance_cm']:.6f} in the file: its physics is out of date")
    return archive_document(seed, COUNT, ACTIVATIONS, {n: variants[n] for n in robots}, rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("seeds", nargs="*", type=int)
    parser.add_argument("--robots", default="nominal", help=f"comma-separated, of: {', '.join(ROBOT_VARIANTS)}")
    parser.add_argument("--from-json", nargs="+", default=[], metavar="FILE")
    parser.add_argument("--name", default=None, help="file name stem (default: the seed, plus -robots when "
                        "variants are in it)")
    args = parser.parse_args()
    documents = [archive_json(p) for p in args.from_json]
    documents += [archive_seed(s, args.robots.split(",")) for s in args.seeds]
    for document in documents:
        stem = args.name or (f"{document['seed']}" + ("" if list(document["robots"]) == ["nominal"] else "-robots"))
        _write(ARCHIVE / f"{stem}.json", document)
        print(f"{ARCHIVE / f'{stem}.json'}: seed {document['seed']}, {len(document['gaits'])} gaits, robots "
              f"{', '.join(document['robots'])}")


if __name__ == "__main__":
    main()
