"""A place or discard cancelled while its motion is being searched for does not move the arm.

On a loaded machine a motion search can outlast the action's dispatch timeout; the dispatcher then
cancels the action. Moving on afterwards put a product into a slot the knowledge base had been told
is still empty (demo_finals: the problem became unsolvable). The handlers check ``should_stop``
between the search and the first motion.
"""
from __future__ import annotations

from types import SimpleNamespace
from typing import List

import pytest

from agile_cell.actions.errors import ActionCancelled
from agile_cell.actions.interfaces import ur_discard, ur_place
from agile_cell.actions.interfaces.action_base import HeldPart
from agile_cell.actions.interfaces.search_signal import MotionSearchSignal
from agile_cell.planning.ros.action_interface import DispatchedAction

HOME_Q = (0.0,) * 7


class FakeArm:
    def __init__(self) -> None:
        self.runs: List[str] = []

    def current_q(self):
        return HOME_Q

    def run(self, segment, label: str, on_tick=None) -> None:
        self.runs.append(label)


def fake_cell(kind: str) -> SimpleNamespace:
    io = SimpleNamespace(attached=lambda: True, set_suction=lambda on: True)
    return SimpleNamespace(io=io, arm=FakeArm(), held=HeldPart("disk_part_bin1_0", kind, object()),
                           prefetcher=SimpleNamespace(take=lambda action_id: None),
                           box_poses=lambda: {}, prefetch_next=lambda action, q: None,
                           motion_search=MotionSearchSignal(lambda on: None))


def action(name: str, *args: str) -> DispatchedAction:
    return DispatchedAction(3, 1, name, {}, tuple(args), 3.0, 0.0)


def test_a_place_cancelled_during_its_motion_search_leaves_the_arm_still(monkeypatch):
    cell = fake_cell("disk_part")
    cancelled = []
    monkeypatch.setattr(ur_place, "place_target", lambda cell, slot, box, kind: (((0.8, 1.7, 0.6), (0, 0, 0, 1)), []))

    def slow_search(*args, **kwargs):
        assert cell.motion_search.on    # the cell paces the search's wall time as real time
        cancelled.append(True)          # the dispatcher's cancel arrives while the search runs
        return SimpleNamespace(duration_s=2.9, approach=None, descend=None, retreat=SimpleNamespace(end=HOME_Q))
    monkeypatch.setattr(ur_place, "plan_place", slow_search)

    place = action("ur_place", "ur10", "station_bin4", "disk_part", "order_1_shipment_0_p0", "shipping_box_0",
                   "belt_offset_3")
    with pytest.raises(ActionCancelled):
        ur_place.UrPlace(cell).run(place, lambda: bool(cancelled))
    assert cancelled and cell.arm.runs == [] and not cell.motion_search.on
    assert cell.held is not None                  # the part is still held: the next plan places it


def test_a_place_cancelled_before_it_starts_does_not_search(monkeypatch):
    cell = fake_cell("disk_part")
    searched = []
    monkeypatch.setattr(ur_place, "plan_place", lambda *args, **kwargs: searched.append(True))
    place = action("ur_place", "ur10", "station_bin4", "disk_part", "order_1_shipment_0_p0", "shipping_box_0",
                   "belt_offset_3")
    with pytest.raises(ActionCancelled):
        ur_place.UrPlace(cell).run(place, lambda: True)
    assert searched == [] and cell.arm.runs == []


def test_a_discard_cancelled_during_its_motion_search_leaves_the_arm_still(monkeypatch):
    cell = fake_cell("faulty")
    cancelled = []

    def slow_search(*args, **kwargs):
        cancelled.append(True)
        return SimpleNamespace(duration_s=4.6, approach=None, retreat=None)
    monkeypatch.setattr(ur_discard, "plan_discard", slow_search)

    with pytest.raises(ActionCancelled):
        ur_discard.UrDiscard(cell).run(action("ur_discard", "ur10", "station_bin3", "faulty"), lambda: bool(cancelled))
    assert cancelled and cell.arm.runs == []
