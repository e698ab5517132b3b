"""Knowledge population: what the sensors and orders say, as knowledge-base updates.

:mod:`knowledge` (pure: objects, static facts, durations, sensed facts and goals of
``pddl/domain.pddl``) and the node :mod:`knowledge_population_node`. May import the shared
``agile_cell.actions`` modules, ``agile_cell.cell``, ``agile_cell.planning``; not ``sim``,
``gear``, the other action subpackages.
"""
