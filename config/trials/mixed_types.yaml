# Parts of all five ARIAC types, none flipped: 12 parts in the bins, two orders of 5
# products each (the second announced 20 s after the start), one shipment per order. Exercises
# grasps and places of every type and an order announced mid-run. Achievable: 30 (2 x 5 x 3).
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin1:   # gear_part_1..3
    models:
      gear_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin2:   # disk_part_1..3
    models:
      disk_part: {xyz_start: [0.125, -0.005, 0.0], xyz_end: [0.125, 0.355, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 3}
  bin3:   # piston_rod_part_1..2
    models:
      piston_rod_part: {xyz_start: [0.125, 0.035, 0.0], xyz_end: [0.125, 0.315, 0.0], rpy: [0, 0, 0],
                        num_models_x: 1, num_models_y: 2}
  bin4:   # gasket_part_1..2
    models:
      gasket_part: {xyz_start: [0.125, 0.035, 0.0], xyz_end: [0.125, 0.315, 0.0], rpy: [0, 0, 0],
                    num_models_x: 1, num_models_y: 2}
  bin5:   # pulley_part_1..2 (0.225 m wide: one at each end of the bin)
    models:
      pulley_part: {xyz_start: [0.125, 0.025, 0.0], xyz_end: [0.125, 0.325, 0.0], rpy: [0, 0, 0],
                    num_models_x: 1, num_models_y: 2}

shipping_boxes:
  - {name: shipping_box_0, position: bin1}
  - {name: shipping_box_1, position: bin2}

orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      gear_a: {type: gear_part, pose: {xyz: [-0.12, -0.22, 0], rpy: [0, 0, 0]}}
      gear_b: {type: gear_part, pose: {xyz: [0.12, -0.22, 0], rpy: [0, 0, 0]}}
      disk: {type: disk_part, pose: {xyz: [0.0, -0.02, 0], rpy: [0, 0, 0]}}
      piston_rod: {type: piston_rod_part, pose: {xyz: [-0.1, 0.2, 0], rpy: [0, 0, 'pi/2']}}
      gasket: {type: gasket_part, pose: {xyz: [0.1, 0.2, 0], rpy: [0, 0, 0]}}
  order_1:
    announcement_condition: time
    announcement_condition_value: 20.0
    products:
      disk_a: {type: disk_part, pose: {xyz: [-0.1, -0.2, 0], rpy: [0, 0, 0]}}
      gear: {type: gear_part, pose: {xyz: [0.12, -0.22, 0], rpy: [0, 0, 'pi/4']}}
      disk_b: {type: disk_part, pose: {xyz: [-0.1, 0.02, 0], rpy: [0, 0, 0]}}
      pulley: {type: pulley_part, pose: {xyz: [0.08, 0.17, 0], rpy: [0, 0, 0]}}
      piston_rod: {type: piston_rod_part, pose: {xyz: [-0.12, 0.22, 0], rpy: [0, 0, 0]}}
