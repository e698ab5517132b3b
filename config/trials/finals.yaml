# Agility, finals style: the ARIAC 2018 challenges that change the task while the cell works, on
# top of the Agility I ones, in one run. The paper's cell (default.yaml: 15 disks, 3 per bin,
# boxes at bin1 and bin2).
# * order_0 (4 disks, t = 0) goes into the box nearest the drone (shipping_box_1).
# * An update, order_0_update_0 at t = 30 s, replaces its goals: 3 of its 4 poses stay, the
#   fourth moves ((0.09, 0.0) -> (0.0, 0.2), turned by pi/2). A disk already on the old pose no
#   longer fills a slot: it is taken out and re-placed (or discarded).
# * order_1 (3 disks along the box's centre line) is announced once a box holds 3 wanted disks
#   (ARIAC's wanted_products condition): the high-priority order, into shipping_box_0.
# * disk_part_11 (bin3, the middle one) is faulty: quality control reports it once it lies in a
#   box under a sensor, and it is taken out, discarded and replaced.
# * The gripper drops the first disk it carries down into shipping_box_0 (half on the slot
#   (0.0, 0.0) of order_1), once: it is cleared from the slot and placed properly.
# * Once 5 products lie in boxes, every logical camera, quality-control sensor and break beam is
#   silent for 20 s: picks use the last sensed poses, a check waits for the sensors.
# Achievable: 21 (order_0's updated shipment complete: 4 x 3; order_1 complete: 3 x 3).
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
  order_0_update_0:
    announcement_condition: time
    announcement_condition_value: 30.0
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [-0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.09, -0.2, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [-0.09, 0.0, 0], rpy: [0, 0, 0]}}
      disk_3: {type: disk_part, pose: {xyz: [0.0, 0.2, 0], rpy: [0, 0, 'pi/2']}}
  order_1:
    announcement_condition: wanted_products
    announcement_condition_value: 3
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [0.0, -0.2, 0], rpy: [0, 0, 0]}}
      disk_1: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
      disk_2: {type: disk_part, pose: {xyz: [0.0, 0.2, 0], rpy: [0, 0, 0]}}

# ARIAC: fails quality control (no points, costs the all-products bonus).
faulty_products:
  - disk_part_11

# ARIAC's faulty gripper: an attached disk entering shipping_box_0's inner area (up to 0.3 m above
# its base, in the box frame) is let go at the destination (same frame), once.
drops:
  drop_regions:
    half_on_the_middle_slot:
      frame: shipping_box_0::box_base
      min: {xyz: [-0.2, -0.3, 0.0]}
      max: {xyz: [0.2, 0.3, 0.3]}
      destination: {xyz: [0.02, 0.05, 0.05], rpy: [0, 0, 0.4]}
      product_type_to_drop: disk_part

# ARIAC's sensor blackout: once 5 products lie in boxes, the sensors are silent for 20 sim s.
sensor_blackout: {product_count: 5, duration: 20}
