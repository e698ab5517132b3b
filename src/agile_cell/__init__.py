"""agile_cell: an ARIAC-style robot cell that plans its own work with PDDL planning."""
