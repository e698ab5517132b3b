# The paper's cell (seed paper, section 4.3): 15 disk_part, 3 in each of the 5 bins, two
# shipping boxes on the belt beside bin1 and bin2, two orders of 6 disks each announced at
# the start, one shipment per order (one box per shipment). Exercises the nominal pick-and-place
# loop. Achievable: 36 (both shipments complete, 6 x 3 each).
time_limit: 500

options:
  insert_models_over_bins: true

# Each bin: a 1 x 3 row of disks along the belt (y), 0.18 m apart, across the middle of the
# bin floor (x = 0.125 m from the grid origin = the bin centre line). Names, in the order GEAR
# gives them (config/trials/README.md): disk_part_1..3 in bin5, 4..6 in bin4, 7..9 in bin1,
# 10..12 in bin3, 13..15 in bin2.
models_over_bins:
  bin1:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin2:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin3:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin4:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin5:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}

# Extension: boxes and their starting logical belt positions (this is also the default).
shipping_boxes:
  - {name: shipping_box_0, position: bin1}
  - {name: shipping_box_1, position: bin2}

# Each order: 6 disks in a 2 x 3 grid in the box frame (x across the belt, y along it),
# 0.18 m apart across and 0.20 m along (disks are 0.126 m wide).
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_4: {type: disk_part, pose: {xyz: [-0.09, 0.2, 0], rpy: [0, 0, 0]}}
      disk_5: {type: disk_part, pose: {xyz: [0.09, 0.2, 0], rpy: [0, 0, 0]}}
  order_1:
    announcement_condition: time
    announcement_condition_value: 0.0
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_4: {type: disk_part, pose: {xyz: [-0.09, 0.2, 0], rpy: [0, 0, 0]}}
      disk_5: {type: disk_part, pose: {xyz: [0.09, 0.2, 0], rpy: [0, 0, 0]}}
