# Three orders and three shipping boxes (no box is spawned during a run, so one box per
# shipment), starting away from the default places: one in the left no-man's land, two beside
# bin3 and bin4. 9 disks and 6 gears in the bins; 11 products ordered; the third order is
# announced 60 s after the start. Achievable: 33 (11 products x 3, every shipment complete).
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin1:   # disk_part_1..3
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin2:   # disk_part_4..6
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin3:   # gear_part_1..3
    models:
      gear_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin4:   # disk_part_7..9
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin5:   # gear_part_4..6
    models:
      gear_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}

shipping_boxes:
  - {name: shipping_box_0, position: left_nomansland}
  - {name: shipping_box_1, position: bin3}
  - {name: shipping_box_2, position: bin4}

orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.15, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.15, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.15, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.09, 0.15, 0], rpy: [0, 0, 0]}}
  order_1:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      gear_0: {type: gear_part, pose: {xyz: [-0.1, 0.15, 0], rpy: [0, 0, 0]}}
      gear_1: {type: gear_part, pose: {xyz: [0.1, 0.15, 0], rpy: [0, 0, 0]}}
  order_2:
    announcement_condition: time
    announcement_condition_value: 60.0
    products:
      gear_0: {type: gear_part, pose: {xyz: [0.0, -0.15, 0], rpy: [0, 0, 0]}}
      gear_1: {type: gear_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 'pi/2']}}
      gear_2: {type: gear_part, pose: {xyz: [0.0, 0.15, 0], rpy: [0, 0, 0]}}
