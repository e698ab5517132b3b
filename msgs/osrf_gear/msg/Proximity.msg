# osrf_gear/Proximity (break beam)
Header header
bool object_detected
float32 min_range
float32 max_range
