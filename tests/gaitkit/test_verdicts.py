"""Every command that prints a tripod answer prints both verdicts, named the same way (gaitkit.render.verdicts),
also on a gait where they disagree: the seed-0 champion's kind, a tripod in nature of gait class "other"."""

import json
import re
from types import SimpleNamespace

import pytest
from gaitkit.sim.analysis import analyse
from gaitkit.sim.model import distance, subunits_to_cm
from gaitkit.sim.robot import default_robot
from gaitkit.sim.sequence import ActivationSequence

from gaitkit.cli import main
from gaitkit.render import verdicts
from tests.cli import GAITS
from tests.gaitkit.run_fixtures import sealed, write_evolve_dir
from tests.sim.test_tripod import UNEQUAL_HALVES

DISAGREEING = ("tripod in nature: yes (alternating support triples, the paper's); "
               "gait class: other (phases)")


def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as exit_info:
        main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert exit_info.value.code == 0, err
    return out, err


def unnamed(text):
    """Lines that give a tripod answer without naming which verdict it is."""
    return [line for line in text.splitlines() if re.match(r"\s*(tripod|class)\s*:", line)]


@pytest.fixture
def champion(tmp_path):
    path = tmp_path / "champion.json"
    path.write_text(json.dumps(UNEQUAL_HALVES))
    return path


def test_the_verdicts_disagree_on_the_champion():
    analysis = analyse(default_robot(), ActivationSequence.from_marked(UNEQUAL_HALVES))
    assert verdicts.both(analysis.tripod_in_nature, analysis.classification) == DISAGREEING


def test_evolve_summary_names_both(monkeypatch):
    from gaitkit.cga.chromosome import parse_chromosome
    from gaitkit.cga.run import Snapshot

    from gaitkit.commands.evolve import summary

    # The seed-0 champion's chromosome, as best.json records it; its expansion is UNEQUAL_HALVES.
    chromosome = parse_chromosome({
        "tail": [["0xC05", 0]], "cycle": [["0x979", 2], ["0x155", 1], ["0xE96", 3], ["0x1B0", 0], ["0x381", 0],
                                          ["0x78B", 0], ["0x03C", 0], ["0x049", 0], ["0x6E5", 0], ["0x464", 0],
                                          ["0x6FE", 0], ["0x090", 0]],
        "coordinators": "0xFA1", "inhibitors": "0x64A0"})
    robot = default_robot()
    best = Snapshot(2000, chromosome, 470000, distance(robot, ActivationSequence.from_marked(UNEQUAL_HALVES)))
    run = SimpleNamespace(robot=robot, best=lambda k: best, populations=[SimpleNamespace(
        stats=[SimpleNamespace(restarts=10)])])
    lines = summary(run)
    assert lines[0].endswith("distance 223.13 cm (300 activations)")
    assert lines[1] == DISAGREEING
    assert lines[2] == "expanded: [-1, 0x969, 0x969, 0x141, 0x696, 0x696, 0x696]"


def test_evolve_prints_both(tmp_path, capsys):
    out, _ = run_cli(capsys, "evolve", "--generations", 5, "--population", 8, "--out", tmp_path / "run")
    best = json.loads((tmp_path / "run" / "best.json").read_text())
    analysis = analyse(default_robot(), ActivationSequence.from_marked(best["expanded"]))
    assert verdicts.both(analysis.tripod_in_nature, analysis.classification) in out.splitlines()
    assert unnamed(out) == []


def test_experiment_prints_both_as_recorded(tmp_path, capsys):
    out, _ = run_cli(capsys, "experiment", "paper", "--generations", 5, "--population", 8, "--populations", 2,
                     "--out", tmp_path / "exp")
    document = json.loads((tmp_path / "exp" / "experiment.json").read_text())
    for k, entry in enumerate(document["populations"], start=1):
        line = next(line for line in out.splitlines() if line.startswith(f"population {k} "))
        assert f"cm, {verdicts.both(entry['tripod'], entry['class'], explained=False)}; " in line
    assert verdicts.LEGEND in out.splitlines()
    assert unnamed(out) == []


def test_show_prints_both(champion, capsys):
    out, _ = run_cli(capsys, "show", champion)
    lines = out.splitlines()
    assert "tripod in nature: yes (alternating support triples, the paper's)" in lines
    index = lines.index("gait class: other (phases)")
    assert lines[index + 1].startswith("  - legs with identical stance timelines")   # the class's evidence
    assert unnamed(out) == []


def test_compare_prints_both_as_named_columns(champion, capsys):
    out, _ = run_cli(capsys, "compare", champion, GAITS / "tripod.json", GAITS / "ripple.json")
    lines = out.splitlines()
    assert lines[1].split("  ")[-2:] == ["tripod in nature", "gait class"]
    rows = {line.split()[0]: line.split()[-2:] for line in lines[2:5]}
    assert rows == {str(champion): ["yes", "other"], str(GAITS / "tripod.json"): ["yes", "tripod"],
                    str(GAITS / "ripple.json"): ["no", "ripple/tetrapod"]}
    assert lines[5] == verdicts.LEGEND


def test_report_shows_both_and_warns_only_within_one_verdict(tmp_path, capsys):
    run = tmp_path / "run"
    write_evolve_dir(run, default_robot(), seed=5, generations=3, snapshots=(3,))
    best = json.loads((run / "best.json").read_text())
    best["expanded"] = UNEQUAL_HALVES
    best["distance_cm"] = subunits_to_cm(distance(default_robot(), ActivationSequence.from_marked(UNEQUAL_HALVES)))
    (run / "best.json").write_text(json.dumps(sealed(best)))
    _, err = run_cli(capsys, "report", run)
    text = (run / "report" / "report.html").read_text()
    assert "<th>tripod in nature</th><th>gait class</th>" in text
    assert '<td class="text">yes</td><td class="text">other</td>' in text
    assert "tripod in nature: yes; gait class: other" in text            # the chart's title
    assert "gait class: other (phases)" in text and "tripod in nature: yes (alternating" in text
    assert "warning" not in err


def test_report_warns_when_a_recorded_verdict_is_not_the_same_verdict_recomputed(tmp_path, capsys):
    from tests.gaitkit.run_fixtures import write_experiment_dir

    write_experiment_dir(tmp_path / "exp", default_robot(), seeds=(1,), generations=3, snapshots=(3,))
    document = json.loads((tmp_path / "exp" / "experiment.json").read_text())
    entry = document["populations"][0]
    entry["tripod"] = not entry["tripod"]
    entry["class"] = "wave/metachronal" if entry["class"] != "wave/metachronal" else "other"
    (tmp_path / "exp" / "experiment.json").write_text(json.dumps(sealed(document)))
    _, err = run_cli(capsys, "report", tmp_path / "exp")
    recorded = verdicts.yes_no(entry["tripod"])
    assert f"warning: population-1: recorded tripod in nature {recorded}, the model gives" in err
    assert f"warning: population-1: recorded gait class {entry['class']}, the model gives" in err
