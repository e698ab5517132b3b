# One order of one disk, for test_cell_pick_place.py: a single disk in bin4, one shipping box
# beside bin4; the disk goes to the box centre. A perfect shipment scores presence 1, all
# products bonus 1 and pose 1 (total 3).
time_limit: 300
options:
  insert_models_over_bins: true
models_over_bins:
  bin4:
    models:
      disk_part: {xyz_start: [0.125, 0.175, 0.0], xyz_end: [0.125, 0.175, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 1}
shipping_boxes:
  - {name: shipping_box_0, position: bin4}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
