# Agility, combined: parts against bin walls at odd yaws, a gear no grasp or rail position
# reaches (bin5's +x/+y corner: reported once and never planned), and too few reachable gears
# (orders want 6, the bins hold 6 of which 5 are reachable: the second shipment ships without its
# last gear, said once). Two orders, two boxes. Achievable: 15 (order_0 complete) + 2 x 4
# (order_1, four of its five products, no bonus) = 23.
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin2:   # gear_part_1
    extra_models:
      gear_minus_y_wall: {type: gear_part, pose: {xyz: [0.3, 0.06, 0], rpy: [0, 0, 1.3]}}
  bin3:   # disk_part_1, disk_part_2, piston_rod_part_1
    extra_models:
      disk_far_wall: {type: disk_part, pose: {xyz: [0.09, 0.30, 0], rpy: [0, 0, 0.4]}}
      disk_plus_y_wall: {type: disk_part, pose: {xyz: [0.30, 0.535, 0], rpy: [0, 0, 1.9]}}
      rod_near_corner: {type: piston_rod_part, pose: {xyz: [0.40, 0.11, 0], rpy: [0, 0, 2.2]}}
  bin4:   # gasket_part_1, pulley_part_1
    extra_models:
      gasket_minus_y_wall: {type: gasket_part, pose: {xyz: [0.25, 0.085, 0], rpy: [0, 0, 2.7]}}
      pulley_plus_y_wall: {type: pulley_part, pose: {xyz: [0.2, 0.47, 0], rpy: [0, 0, 0.9]}}
  bin5:   # gear_part_2..6 (gear_part_3 is out of reach)
    extra_models:
      gear_plus_y_wall: {type: gear_part, pose: {xyz: [0.25, 0.555, 0], rpy: [0, 0, -0.8]}}
      gear_plus_x_plus_y: {type: gear_part, pose: {xyz: [0.43, 0.55, 0], rpy: [0, 0, 2.3]}}
      gear_far_wall: {type: gear_part, pose: {xyz: [0.065, 0.30, 0], rpy: [0, 0, 1.1]}}
      gear_minus_y_corner: {type: gear_part, pose: {xyz: [0.435, 0.065, 0], rpy: [0, 0, 0.4]}}
      gear_far_minus_y: {type: gear_part, pose: {xyz: [0.07, 0.07, 0], rpy: [0, 0, 2.9]}}

shipping_boxes:
  - {name: shipping_box_0, position: bin3}
  - {name: shipping_box_1, position: bin4}

orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      gear_a: {type: gear_part, pose: {xyz: [-0.12, -0.22, 0], rpy: [0, 0, 0]}}
      gear_b: {type: gear_part, pose: {xyz: [0.12, -0.22, 0], rpy: [0, 0, 0.5]}}
      gear_c: {type: gear_part, pose: {xyz: [-0.12, 0.0, 0], rpy: [0, 0, 0]}}
      disk: {type: disk_part, pose: {xyz: [0.1, 0.0, 0], rpy: [0, 0, 0]}}
      piston_rod: {type: piston_rod_part, pose: {xyz: [0.0, 0.2, 0], rpy: [0, 0, 'pi/2']}}
  order_1:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      gear_a: {type: gear_part, pose: {xyz: [-0.12, -0.22, 0], rpy: [0, 0, 0]}}
      gear_b: {type: gear_part, pose: {xyz: [0.12, -0.22, 0], rpy: [0, 0, 0]}}
      gear_c: {type: gear_part, pose: {xyz: [-0.12, 0.0, 0], rpy: [0, 0, 0]}}
      disk: {type: disk_part, pose: {xyz: [0.1, 0.0, 0], rpy: [0, 0, 0]}}
      gasket: {type: gasket_part, pose: {xyz: [0.0, 0.2, 0], rpy: [0, 0, 0]}}
