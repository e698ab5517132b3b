# agile_cell: what the knowledge population knows beside the knowledge base's facts, latched on
# /knowledge_population/cell_model and republished whole on every change: the sensed parts'
# poses, the slots' poses in their boxes, each box's shipment and start position, the strays.
CellPart[] parts
CellSlot[] slots
CellBox[] boxes
CellStray[] strays           # products in boxes that fill no slot
string[] belt_offsets          # the PDDL belt offset objects, in order
