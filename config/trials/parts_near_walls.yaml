# Agility: parts spread over the bins, many against a bin wall or in a corner, at odd yaws (the
# case where a pick from one fixed station per bin failed: "no clear pick ... closest obstacles:
# bin5/wall+x, bin5/wall+y"). One order of 6 products: 4 gears (bin5 holds 5 gears, every one
# near a wall), a disk and a piston rod (bin4, near its walls). Every pose is one the trial
# loader accepts (footprint inside the 2 cm walls). One gear (bin5's +x/+y corner) is out of reach
# of every grasp and rail position: it is reported once and another gear is used.
# Achievable: 18 (the order complete, 6 x 3).
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin4:   # disk_part_1, disk_part_2, piston_rod_part_1
    extra_models:
      disk_far_wall: {type: disk_part, pose: {xyz: [-0.035, 0.165, 0], rpy: [0, 0, 0.4]}}
      disk_plus_y_wall: {type: disk_part, pose: {xyz: [0.175, 0.4, 0], rpy: [0, 0, 1.9]}}
      rod_near_corner: {type: piston_rod_part, pose: {xyz: [0.275, -0.025, 0], rpy: [0, 0, 2.2]}}
  bin5:   # gear_part_1..5
    extra_models:
      gear_plus_y_wall: {type: gear_part, pose: {xyz: [0.125, 0.42, 0], rpy: [0, 0, -0.8]}}
      gear_plus_x_plus_y: {type: gear_part, pose: {xyz: [0.315, 0.425, 0], rpy: [0, 0, 2.3]}}
      gear_far_wall: {type: gear_part, pose: {xyz: [-0.06, 0.165, 0], rpy: [0, 0, 1.1]}}
      gear_minus_y_corner: {type: gear_part, pose: {xyz: [0.31, -0.07, 0], rpy: [0, 0, 0.4]}}
      gear_far_minus_y: {type: gear_part, pose: {xyz: [-0.055, -0.065, 0], rpy: [0, 0, 2.9]}}

shipping_boxes:
  - {name: shipping_box_0, position: bin4}

orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      gear_a: {type: gear_part, pose: {xyz: [-0.12, -0.22, 0], rpy: [0, 0, 0]}}
      gear_b: {type: gear_part, pose: {xyz: [0.12, -0.22, 0], rpy: [0, 0, 0.5]}}
      gear_c: {type: gear_part, pose: {xyz: [-0.12, 0.0, 0], rpy: [0, 0, 0]}}
      gear_d: {type: gear_part, pose: {xyz: [0.12, 0.0, 0], rpy: [0, 0, 'pi/2']}}
      disk: {type: disk_part, pose: {xyz: [-0.1, 0.2, 0], rpy: [0, 0, 0]}}
      piston_rod: {type: piston_rod_part, pose: {xyz: [0.1, 0.2, 0], rpy: [0, 0, 'pi/2']}}
