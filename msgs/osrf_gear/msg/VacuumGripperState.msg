# osrf_gear/VacuumGripperState
bool enabled
bool attached
