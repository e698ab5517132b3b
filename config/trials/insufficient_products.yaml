# Agility: ARIAC's insufficient-products case. The paper's two orders of 6 disks, but only 10
# disks in the bins (2 per bin). The cell ships order_0 complete and order_1 with the 4 disks
# left (it gives up its last 2 slots and says so once), then the run ends; it must not burn
# its replans on goals no part can reach. Achievable: 18 (order_0) + 4 x 2 (order_1, no bonus) = 26.
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin1:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}
  bin2:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}
  bin3:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}
  bin4:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}
  bin5:
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 2}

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
