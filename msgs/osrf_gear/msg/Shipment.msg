# ARIAC 2018 shipment (osrf_gear/Shipment)
string shipment_type
Product[] products
