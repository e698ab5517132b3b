# A team sensor layout, one sensor of each type GEAR lets a team place, for team_sensors.test:
# a logical camera 0.4 m above the disk in bin1, a break beam across shipping_box_0 (at bin1),
# and a proximity sensor, a laser profiler and a depth camera looking down at the empty belt.
time_limit: 60
options:
  insert_models_over_bins: true
models_over_bins:
  bin1:
    models:
      disk_part: {xyz_start: [0.125, 0.175, 0.0], xyz_end: [0.125, 0.175, 0.0], rpy: [0, 0, 0],
                  num_models_x: 1, num_models_y: 1}
shipping_boxes:
  - {name: shipping_box_0, position: bin1}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    shipment_count: 1
    products:
      disk_0: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
sensors:
  logical_camera_1:
    type: logical_camera
    pose: {xyz: [-0.775, -0.49, 1.15], rpy: [0, 'pi/2', 0]}
  break_beam_1:
    type: break_beam
    pose: {xyz: [1.25, -0.49, 0.63], rpy: [0, 0, 'pi']}
  proximity_sensor_1:
    type: proximity_sensor
    pose: {xyz: [0.8, 1.94, 0.68], rpy: [0, 'pi/2', 0]}
  laser_profiler_1:
    type: laser_profiler
    pose: {xyz: [0.8, 1.13, 1.0], rpy: [0, 'pi/2', 0]}
  depth_camera_1:
    type: depth_camera
    pose: {xyz: [0.8, 2.75, 1.2], rpy: [0, 'pi/2', 0]}
