# osrf_gear/StorageUnit
string unit_id
