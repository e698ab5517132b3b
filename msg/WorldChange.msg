# Continuous sensing (agile_cell.actions.population.divergence): the sensed world differs from the
# knowledge base in one respect, confirmed by every watch for a while. Published by the knowledge
# population on ~world_changed; the planning loop replans when `replan` is true.
time stamp          # sim time of the confirmation
string kind         # a DivergenceKind value: part_gone, part_moved, part_appeared, product_gone, product_appeared
string subject      # the part, or the slot (box divergences)
string box          # the box concerned ('' for bin parts)
string detail       # for people
bool replan         # the running plan relies on what changed
