"""The planner core's extension point: improvers loaded from ``module:attribute`` specs, and the
planner interface's ``~plan_improvers`` that names them."""
from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

from agile_cell.domains.order_search import (CELL_ORDER_SEARCH, IMPROVER_SPECS, ORDER_SEARCHES,
                                                      PAPER_ORDER_SEARCH)
from agile_cell.params import ParamError
from agile_cell.planning.pddl.parser import load_domain
from agile_cell.planning.planner.improvers import ImproverLoadError, PlanImprover, improver_for, load_improvers
from agile_cell.planning.ros.planner_interface_node import PlannerInterfaceConfig

from planner_files import CELL_DOMAIN, DATA, PAPER

ROOT = Path(__file__).resolve().parents[2]
LAUNCHES = ("launch/includes/planner_interface.launch", "launch/planning.launch")


def getter(values):
    return lambda name, default=None: values.get(name, default)


def test_specs_load_the_objects_they_name_in_order():
    assert load_improvers(IMPROVER_SPECS) == ORDER_SEARCHES
    assert load_improvers(("", " ")) == ()
    assert all(isinstance(improver, PlanImprover) for improver in ORDER_SEARCHES)


@pytest.mark.parametrize("spec, says", [
    ("agile_cell.domains.order_search", "is not 'package.module:attribute'"),
    ("agile_cell.domains.order_search:CELL_ORDER_SEARCH:x", "is not 'package.module:attribute'"),
    ("__import__('os').system('true'):x", "is not 'package.module:attribute'"),
    ("no_such_package.improvers:IMPROVER", "cannot import no_such_package.improvers"),
    ("agile_cell.domains.order_search:NO_SUCH_IMPROVER", "has no attribute NO_SUCH_IMPROVER"),
    ("agile_cell.planning.planner.improvers:load_improvers", "is not a PlanImprover instance"),
    ("agile_cell.domains.order_search:OrderSearch", "is not a PlanImprover instance"),
])
def test_a_bad_spec_is_a_typed_error_naming_it(spec, says):
    with pytest.raises(ImproverLoadError) as raised:
        load_improvers(("", spec))
    assert raised.value.spec == spec and says in raised.value.reason and "\n" not in str(raised.value)


def test_each_domain_gets_the_improver_that_recognises_it():
    cell, paper = load_domain(CELL_DOMAIN), load_domain(str(Path(PAPER) / "domain.pddl"))
    mini = load_domain(str(Path(DATA) / "planner" / "minicell_domain.pddl"))
    assert improver_for(ORDER_SEARCHES, cell) is CELL_ORDER_SEARCH
    assert improver_for(ORDER_SEARCHES, paper) is PAPER_ORDER_SEARCH
    assert improver_for(ORDER_SEARCHES, mini) is None and improver_for((), cell) is None


def test_the_planner_interface_loads_no_improver_unless_told():
    assert PlannerInterfaceConfig.from_params(getter({})).improvers() == ()
    told = PlannerInterfaceConfig.from_params(getter({"~plan_improvers": ",".join(IMPROVER_SPECS)}))
    assert told.plan_improvers == IMPROVER_SPECS and told.improvers() == ORDER_SEARCHES


def test_a_bad_improver_spec_stops_the_planner_interface_naming_the_parameter():
    with pytest.raises(ParamError) as raised:
        PlannerInterfaceConfig.from_params(getter({"~plan_improvers": ["no_such_package.improvers:IMPROVER"]}))
    assert raised.value.param == "~plan_improvers" and "\n" not in str(raised.value)
    assert "cannot import no_such_package.improvers" in str(raised.value)


@pytest.mark.parametrize("launch", LAUNCHES)
def test_the_launch_files_load_the_cells_improvers_by_default(launch):
    args = {arg.get("name"): arg.get("default") for arg in ElementTree.parse(ROOT / launch).getroot().findall("arg")}
    assert tuple(args["plan_improvers"].split(",")) == IMPROVER_SPECS
