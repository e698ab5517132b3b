# osrf_gear/ConveyorBeltState: power in percent
float64 power
bool enabled
