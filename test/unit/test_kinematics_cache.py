"""The kinematics' facts kept between runs give the same cell model, and never a stale one."""
from __future__ import annotations

import json
import os
import types

import pytest

from agile_cell.actions import kinematics_cache as cache
from agile_cell.actions.duration_model import DurationModel
from agile_cell.actions.model_source import NOMINAL_PART, build_cell_model


@pytest.fixture(scope="module")
def computed() -> cache.KinematicFacts:
    return cache.compute(NOMINAL_PART)


def test_the_facts_survive_the_file_unchanged(computed):
    again = cache.from_json(json.loads(json.dumps(cache.to_json(computed))))
    assert again == computed


def test_a_second_start_reads_what_the_first_kept_and_builds_the_same_model(tmp_path, computed):
    first, outcome = cache.kinematic_facts(NOMINAL_PART, str(tmp_path))
    assert not outcome.hit and outcome.write_error is None and os.path.isfile(outcome.path)
    second, outcome = cache.kinematic_facts(NOMINAL_PART, str(tmp_path))
    assert outcome.hit
    model = DurationModel({"ur_pick": 1.1})
    assert build_cell_model(model, second) == build_cell_model(model, computed) == build_cell_model(model)


@pytest.mark.parametrize("content", ["", "{not json", '{"format": 0}', '{"format": 1, "reach": {}}'])
def test_a_torn_or_foreign_file_is_recomputed_and_replaced(tmp_path, computed, content):
    path = cache.cache_path(str(tmp_path), NOMINAL_PART)
    with open(path, "w", encoding="utf-8") as stream:
        stream.write(content)
    facts, outcome = cache.kinematic_facts(NOMINAL_PART, str(tmp_path))
    assert facts == computed and not outcome.hit
    assert cache.kinematic_facts(NOMINAL_PART, str(tmp_path))[1].hit


def test_an_unwritable_place_still_gives_the_facts_and_says_why(tmp_path, computed):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    facts, outcome = cache.kinematic_facts(NOMINAL_PART, str(blocker / "cache"))
    assert facts == computed and not outcome.hit and outcome.write_error


def test_no_cache_folder_computes_and_writes_nothing(computed):
    facts, outcome = cache.kinematic_facts(NOMINAL_PART, "")
    assert facts == computed and outcome.path is None and not outcome.hit


def test_any_change_to_the_source_names_another_file(tmp_path):
    folder = tmp_path / "fake_kinematics"
    folder.mkdir()
    (folder / "__init__.py").write_text("")
    (folder / "motion.py").write_text("STEP = 1\n")
    package = types.SimpleNamespace(__file__=str(folder / "__init__.py"), __name__="fake_kinematics")
    before = cache.source_key(NOMINAL_PART, [package])
    (folder / "motion.py").write_text("STEP = 2\n")
    changed = cache.source_key(NOMINAL_PART, [package])
    (folder / "extra.py").write_text("")
    added = cache.source_key(NOMINAL_PART, [package])
    assert len({before, changed, added}) == 3
    assert cache.source_key("gear_part", [package]) != added


def test_the_real_key_covers_the_cell_description_and_the_kinematics():
    names = {p.__name__ for p in cache.SOURCE_PACKAGES}
    assert names == {"agile_cell.cell", "agile_cell.kinematics"}
