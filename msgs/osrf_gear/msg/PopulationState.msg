# State of the object population (ARIAC 2018): is it running?
bool enabled
