# agile_cell: a shipping box on the belt and the shipment it carries ('' while unassigned)
string name
string shipment_type
string start_position          # the logical belt position it started at
