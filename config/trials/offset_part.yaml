# The default cell, except that one disk in bin3 lies 5 cm off its grid place (3 cm in x,
# -4 cm in y): the paper's motivating case, where a part is not where the plan expects it and
# the cell must sense it rather than trust the nominal layout. Achievable: 36 (both shipments
# complete, 6 x 3 each).
time_limit: 500

options:
  insert_models_over_bins: true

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
    # The two end places of the row (disk_part_7, disk_part_8) ...
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}
    # ... and the middle one (disk_part_9), moved from its usual (0.125, 0.175) to (0.155, 0.135).
    extra_models:
      displaced_disk: {type: disk_part, pose: {xyz: [0.155, 0.135, 0.0], rpy: [0, 0, 0]}}
  bin4:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin5:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}

shipping_boxes:
  - {name: shipping_box_0, position: bin1}
  - {name: shipping_box_1, position: bin2}

orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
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
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_4: {type: disk_part, pose: {xyz: [-0.09, 0.2, 0], rpy: [0, 0, 0]}}
      disk_5: {type: disk_part, pose: {xyz: [0.09, 0.2, 0], rpy: [0, 0, 0]}}
