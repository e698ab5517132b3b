# Agility, combined: every ARIAC 2018 agility challenge this cell handles, in one run.
# * Parts against bin walls at odd yaws (bins 2-5): picked off-centre or tilted, then placed.
# * A gear no grasp or rail position reaches (gear_part_2, bin5's +x/+y corner): reported once,
#   never planned.
# * Insufficient products: the orders want 6 gears, the bins hold 6 of which 5 are reachable, so
#   order_1 ships without one gear (said once).
# * Faulty products: disk_part_2 (bin3, against its far wall) is faulty; quality control (belt
#   positions bin3 and bin5) reports it once it lies in a box there, and the cell takes it out,
#   discards it and places the spare disk (disk_part_1, bin1) instead. Bin3's disks are the ones
#   next to the boxes, so the plan takes the faulty one first.
# * A drop into a box: the first disk carried down into shipping_box_0 is dropped at (0.1, 0.06)
#   in the box frame, yaw 0.4: 6 cm from the disk slot (0.1, 0.0) of either order, half on it, so
#   it blocks that slot until it is taken out and placed properly (or discarded and replaced).
# Two orders of 5, two boxes (at bin3 and bin4). Achievable: 15 (order_0 complete: 3 gears, a
# disk, the piston rod, 5 x 3) + 8 (order_1: 2 gears, a disk, the gasket; its third gear is
# missing, 4 x 2 without the bonus) = 23 of 30. Faulty and dropped products change nothing in
# the achievable maximum: 2 good disks remain for the 2 disk slots, and a dropped disk can be
# used again.
time_limit: 500

options:
  insert_models_over_bins: true

models_over_bins:
  bin1:   # disk_part_1 (the spare for the faulty disk)
    extra_models:
      disk_spare: {type: disk_part, pose: {xyz: [0.125, 0.175, 0], rpy: [0, 0, 0.3]}}
  bin2:   # gear_part_6
    extra_models:
      gear_minus_y_wall: {type: gear_part, pose: {xyz: [0.175, -0.075, 0], rpy: [0, 0, 1.3]}}
  bin3:   # disk_part_2 (faulty), disk_part_3, piston_rod_part_1
    extra_models:
      disk_far_wall: {type: disk_part, pose: {xyz: [-0.035, 0.165, 0], rpy: [0, 0, 0.4]}}
      disk_plus_y_wall: {type: disk_part, pose: {xyz: [0.175, 0.4, 0], rpy: [0, 0, 1.9]}}
      rod_near_corner: {type: piston_rod_part, pose: {xyz: [0.275, -0.025, 0], rpy: [0, 0, 2.2]}}
  bin4:   # gasket_part_1, pulley_part_1
    extra_models:
      gasket_minus_y_wall: {type: gasket_part, pose: {xyz: [0.125, -0.05, 0], rpy: [0, 0, 2.7]}}
      pulley_plus_y_wall: {type: pulley_part, pose: {xyz: [0.075, 0.335, 0], rpy: [0, 0, 0.9]}}
  bin5:   # gear_part_1..5 (gear_part_2 is out of reach)
    extra_models:
      gear_plus_y_wall: {type: gear_part, pose: {xyz: [0.125, 0.42, 0], rpy: [0, 0, -0.8]}}
      gear_plus_x_plus_y: {type: gear_part, pose: {xyz: [0.315, 0.425, 0], rpy: [0, 0, 2.3]}}
      gear_far_wall: {type: gear_part, pose: {xyz: [-0.06, 0.165, 0], rpy: [0, 0, 1.1]}}
      gear_minus_y_corner: {type: gear_part, pose: {xyz: [0.31, -0.07, 0], rpy: [0, 0, 0.4]}}
      gear_far_minus_y: {type: gear_part, pose: {xyz: [-0.055, -0.065, 0], rpy: [0, 0, 2.9]}}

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

# ARIAC: fails quality control (no points, costs the all-products bonus).
faulty_products:
  - disk_part_2

# ARIAC's faulty gripper: an attached disk entering the region (shipping_box_0's inner area up to
# 0.3 m above its base, in the box frame) is let go at the destination (same frame), once.
drops:
  drop_regions:
    half_on_the_disk_slot:
      frame: shipping_box_0::box_base
      min: {xyz: [-0.2, -0.3, 0.0]}
      max: {xyz: [0.2, 0.3, 0.3]}
      destination: {xyz: [0.1, 0.06, 0.05], rpy: [0, 0, 0.4]}
      product_type_to_drop: disk_part
