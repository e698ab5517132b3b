"""GEAR's belt population: spawn times count from the previous spawn, at the belt's rate, looping,
from a pool per type."""
from __future__ import annotations

from typing import List

from agile_cell.sim.belt_population import BeltPopulation
from agile_cell.sim.trial_model import BeltModel

GEAR_AT_2 = BeltModel("gear_part", 2.0, (0.1, 0.0, 0.1), (0.0, 0.0, 0.0))
DISK_AT_1 = BeltModel("disk_part", 1.0, (0.0, 0.0, 0.1), (0.0, 0.0, 0.0))


def run(population: BeltPopulation, seconds: float, rate: float = 1.0) -> List[str]:
    names = []
    for _ in range(int(round(seconds / 0.1))):
        names += [spawn.name for spawn in population.update(0.1, rate)]
    return names


def test_nothing_spawns_before_activation_or_while_the_belt_stands():
    population = BeltPopulation([GEAR_AT_2], start_index=2, cycles=5)
    assert run(population, 5.0) == []
    population.activate()
    assert population.enabled
    assert run(population, 5.0, rate=0.0) == []


def test_times_count_from_the_previous_spawn_and_the_sequence_loops():
    population = BeltPopulation([GEAR_AT_2, DISK_AT_1], start_index=2, cycles=5)
    population.activate()
    # sorted by time: the disk after 1 s, the gear 2 s later, then again from the start
    assert run(population, 1.05) == ["disk_part_2"]
    assert run(population, 2.0) == ["gear_part_2"]
    assert run(population, 1.0) == ["disk_part_3"]


def test_half_power_takes_twice_as_long():
    population = BeltPopulation([DISK_AT_1], start_index=0, cycles=5)
    population.activate()
    assert run(population, 1.55, rate=0.5) == []
    assert run(population, 0.5, rate=0.5) == ["disk_part_0"]


def test_the_pool_of_a_type_runs_dry():
    population = BeltPopulation([DISK_AT_1], start_index=2, cycles=3)     # pool disk_part_0..2
    population.activate()
    assert run(population, 10.0) == ["disk_part_2"]


def test_pause_resume_and_restart():
    population = BeltPopulation([GEAR_AT_2], start_index=0, cycles=5)
    population.activate()
    run(population, 1.5)
    population.pause()
    assert not population.enabled and run(population, 5.0) == []
    population.resume()
    assert run(population, 0.6) == ["gear_part_0"]
    run(population, 1.5)
    population.restart()
    assert run(population, 1.5) == []
    assert run(population, 0.6) == ["gear_part_1"]
