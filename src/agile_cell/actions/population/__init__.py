"""Knowledge population: what the sensors and orders say, as knowledge-base updates.

The node :mod:`knowledge_population_node` only wires ROS to: :mod:`populator` (the sequence of reads
and updates: first fill, re-sense, continuous sensing, orders; no rospy, ports injected),
:mod:`policy` (pure: strays, moves of the belt back, slots given up, the held part, parts no pick
reaches, as updates plus typed events the node logs), :mod:`orders_intake` (pure: orders booked into
slots and goals), :mod:`knowledge` (pure: objects, static facts, durations, sensed facts and goals of
``pddl/domain.pddl``), :mod:`reports` (pure: the cell model message, log lines), :mod:`sensors`
(the reads of the cell's sensors), :mod:`box_reader` (the boxes' contents), :mod:`exclusions` (what
the action interfaces found impossible), :mod:`divergence` (pure), :mod:`world_watch` (continuous
sensing), :mod:`running_actions` (the dispatched actions, the strays taken out) and :mod:`config`.
May import the shared ``agile_cell.actions`` modules, ``agile_cell.cell``, ``agile_cell.planning``;
not ``sim``, ``gear``, the other action subpackages.

What the population makes of the boxes and the parts left:

Box contents: the belt cameras' products in each box are read against its slots
(:mod:`agile_cell.actions.box_contents`): a good product at a slot's pose fills it; every other
product is a stray object (``stray_<i>``, with ``stray_kind``, ``stray_blocks`` or
``stray_loose``, ``stray_in``, the box's ``strays`` count), reported once when first seen.
The quality-control sensors (**/ariac/quality_control_sensor_1**, **_2**) are read whenever a
box rests under one: the products they report are faulty (kind ``faulty``) until they leave the
box (a reading without them, or a take-out of them that succeeded: a good product placed where a
faulty one lay is good). A box with nothing in it at the start is ``checked``. While a repair needs it (a stray in
a box on the belt, or open slots in a box past every placeable position), the belt may also
move back (``belt_can_move`` to lower offsets). Places an action interface found impossible
with the part held now (**/cell_actions/excluded_places**) lose their ``can_place`` until the
gripper holds another part.

Insufficient products (ARIAC): when the good parts of a type left (in bins, not excluded, or
held) are fewer than the open slots of that type, the surplus slots are given up (removed with
their goals, the box's ``unfilled`` lowered), first the slots whose product would rest on two
others (``knowledge.bridging_slots``), then from the box the drone takes last, and reported
once each: the boxes ship as complete as possible instead of the planner finding no plan. A
slot a product no pick can lift lies in (``box_contents``: stuck, upside down after a drop, say)
is given up the same way, and the box ships with that product.

A held part whose place failed from two places (no motion: a bad grasp) is called ``faulty`` in the
knowledge base at the next re-sensing, the kind no slot takes: the plan discards it and uses another
part, instead of finding no plan once every place for it is withdrawn.
"""
