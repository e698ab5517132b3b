# ARIAC 2018 order (osrf_gear/Order)
string order_id
Shipment[] shipments
