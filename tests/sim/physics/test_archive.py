"""The archived physics of the gait families (tests/data/families) is today's, and the model does not fall back on it.

When one of the first three fails, physics or the families changed: write the archive again
(``scripts/archive_families.py``, its doc says how) in the same commit. The last one guards the model's
held-out figures (docs/physics.md): a model change that lowers them must say so and move the floor.
"""

from pathlib import Path

import pytest
from gaitkit.sim.physics.archive import FORMAT, KEPT, mjcf_digest, read_archive
from gaitkit.sim.physics.compare import model_distances_cm, pearson
from gaitkit.sim.physics.families import generate, robot_variants
from gaitkit.sim.physics.heldout import TUNING_SEED, spearman
from gaitkit.sim.physics.simulate import simulate
from gaitkit.sim.robot import default_robot

ARCHIVE = Path(__file__).resolve().parents[2] / "data" / "families"
#: The held-out nominal figures on 2026-12-22 were r 0.780, rho 0.759 (960 gaits, seeds 0-9).
HELD_OUT_FLOOR = (0.77, 0.75)


@pytest.fixture(scope="module")
def archive():
    return read_archive(ARCHIVE)


def test_the_archive_holds_tuning_and_held_out_seeds_on_several_robots(archive):
    documents, gaits = archive
    seeds = {d["seed"] for d in documents}
    assert set(range(10)) <= seeds and set(range(TUNING_SEED, TUNING_SEED + 10)) <= seeds
    assert {g.robot for g in gaits} == set(robot_variants(default_robot()))
    assert all(d["format"] == FORMAT for d in documents) and len({g.key for g in gaits}) == len(gaits)


def test_archived_gaits_are_the_gaits_the_families_generate(archive):
    documents, gaits = archive
    by_seed = {}
    for g in gaits:
        by_seed.setdefault(g.seed, {})[(g.family, g.index)] = g.sequence
    for document in documents:
        for family in document["families"]:
            for index, sequence in enumerate(generate(family, document["seed"], document["count"])):
                assert by_seed[document["seed"]][(family, index)] == sequence, (document["seed"], family, index)


def test_archived_physics_is_built_from_todays_mjcf(archive):
    variants = robot_variants(default_robot())
    for document in archive[0]:
        for name, digest in document["robots"].items():
            assert mjcf_digest(variants[name]) == digest, (document["seed"], name)


def test_archived_gaits_walk_in_physics_as_archived(archive):
    # A few gaits of different robots and families, the ones that walk farthest (the most sensitive to a change).
    gaits = archive[1]
    variants = robot_variants(default_robot())
    for name in ("nominal", "slow-lift-L1"):
        chosen = sorted((g for g in gaits if g.robot == name), key=lambda g: -abs(g.physics["distance_cm"]))[:2]
        for g, result in zip(chosen, simulate(variants[name], [g.sequence for g in chosen]), strict=True):
            now = result.as_dict()
            for key in KEPT:
                assert now[key] == pytest.approx(g.physics[key], abs=1e-5), (g.key, key)


def test_the_model_keeps_its_held_out_figures(archive):
    held = [g for g in archive[1] if g.seed < TUNING_SEED and g.robot == "nominal"]
    model = model_distances_cm(default_robot(), [g.sequence for g in held])
    physics = [g.physics["distance_cm"] for g in held]
    assert len(held) >= 960
    assert pearson(model, physics) >= HELD_OUT_FLOOR[0] and spearman(model, physics) >= HELD_OUT_FLOOR[1]
