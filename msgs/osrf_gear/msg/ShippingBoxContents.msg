# osrf_gear/ShippingBoxContents (2018 development-mode topic /ariac/shipping_boxes)
string shipping_box
DetectedProduct[] products
