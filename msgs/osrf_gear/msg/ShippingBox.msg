# osrf_gear/ShippingBox
string shipping_box
Shipment shipment
