"""Measurements CSVs: every walk read with what was measured, every problem one line naming row and column."""

import pytest
from gaitkit.sim.errors import InputError
from gaitkit.sim.measurements import read_measurements
from gaitkit.sim.sequence import ActivationSequence

TRIPOD = "[1, -1, 2]"


def _load(path):
    return ActivationSequence.from_marked([int(v) for v in path.read_text().strip("[]\n").split(",")], str(path))


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "gaits").mkdir()
    (tmp_path / "gaits" / "tripod.json").write_text(TRIPOD)
    return tmp_path


def _csv(folder, text):
    path = folder / "walks.csv"
    path.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
    return path


def test_rows_comments_optional_columns_and_empty_cells(folder):
    path = _csv(folder, "# measured on the kitchen floor\n"
                        "gait, activations, distance_cm, heading_deg, lateral_cm\n"
                        "gaits/tripod.json,100,24.5,-3,1.25\n"
                        "\n"
                        f"{folder / 'gaits' / 'tripod.json'},50,12,,\n")
    walks = read_measurements(path, _load)
    assert [(w.activations, w.measured(), w.label) for w in walks] == [
        (100, (24.5, 1.25, -3.0), "gaits/tripod.json"), (50, (12.0, None, None), str(folder / "gaits/tripod.json"))]
    assert walks[0].sequence == ActivationSequence([1], [2])


@pytest.mark.parametrize(("text", "where", "problem"), [
    ("gait,activations\ngaits/tripod.json,1\n", "row 1", "missing column distance_cm"),
    ("gait,activations,distance_cm,speed\n", "row 1, column 4", "unknown column 'speed'"),
    ("gait,activations,distance_cm,gait\n", "row 1, column 4", "column gait given twice"),
    ("gait,activations,distance_cm\n", None, "no walks: only a header"),
    ("", None, "empty"),
    ("gait,activations,distance_cm\ngaits/tripod.json,100\n", "row 2", "has 2 cells, the header 3"),
    ("gait,activations,distance_cm\ngaits/none.json,100,3\n", "row 2, column gait", "no such gait file"),
    ("gait,activations,distance_cm\n,100,3\n", "row 2, column gait", "empty: name a gait file"),
    ("gait,activations,distance_cm\ngaits/tripod.json,1.5,3\n", "row 2, column activations",
     "must be an integer, got '1.5'"),
    ("gait,activations,distance_cm\ngaits/tripod.json,0,3\n", "row 2, column activations", "must lie in [1, 10000]"),
    ("#c\ngait,activations,distance_cm\ngaits/tripod.json,5,far\n", "row 3, column distance_cm",
     "must be a number, got 'far'"),
    ("gait,activations,distance_cm\ngaits/tripod.json,5,nan\n", "row 2, column distance_cm", "must be finite"),
    ("gait,activations,distance_cm\ngaits/tripod.json,5,\n", "row 2, column distance_cm", "every walk needs"),
    ("gait,activations,distance_cm,heading_deg\ngaits/tripod.json,5,1,1e9\n", "row 2, column heading_deg",
     "within +-3600"),
    (b"gait,activations,distance_cm\n\xff\n", None, "not UTF-8 text"),
])
def test_bad_files_name_the_row_and_column(folder, text, where, problem):
    path = _csv(folder, text)
    with pytest.raises(InputError) as caught:
        read_measurements(path, _load)
    error = caught.value
    assert (error.source, error.field) == (str(path), where)
    assert problem in error.problem
    assert "\n" not in error.line()


def test_rows_are_the_lines_they_start_on_and_a_huge_cell_is_one_line(folder):
    path = _csv(folder, 'gait,activations,distance_cm\ngaits/tripod.json,100,"1\n"\ngaits/tripod.json,100,x\n')
    with pytest.raises(InputError) as caught:
        read_measurements(path, _load)
    assert caught.value.field == "row 4, column distance_cm"
    path = _csv(folder, "gait,activations,distance_cm\n" + "g" * 200_000 + ",1,1\n")
    with pytest.raises(InputError) as caught:
        read_measurements(path, _load)
    assert caught.value.field == "row 2" and "not CSV" in caught.value.problem


def test_a_bad_gait_file_is_named_with_its_row(folder):
    (folder / "gaits" / "bad.json").write_text('{"a": 1}')
    path = _csv(folder, "gait,activations,distance_cm\ngaits/bad.json,100,3\n")

    def refuse(gait_path):
        raise InputError(gait_path, None, "not a gait")

    with pytest.raises(InputError) as caught:
        read_measurements(path, refuse)
    assert caught.value.field == "row 2, column gait"
    assert caught.value.problem == f"gaits/bad.json: {folder / 'gaits' / 'bad.json'}: not a gait"

