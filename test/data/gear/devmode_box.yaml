# GEAR's development-mode scoring situation, in this project's words: an order of two piston rods
# and three gears (through model_type_aliases, shipped twice), and the products of one shipment
# spawned into shipping_box_0 at the start (models_to_spawn in its box_base frame), all in place
# but the third gear, which lies 5 cm off its place. Submitting the box scores presence 5 + bonus 5
# + pose 4 = 14 (test/rostest/gear_devmode.test).
options:
  spawn_extra_models: true
  start_box_at_belt_center: true
  model_type_aliases: {rod: piston_rod_part, cog: gear_part}
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    shipment_count: 2
    products:
      rod_a: {type: rod, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 'pi/2']}}
      rod_b: {type: rod, pose: {xyz: [-0.1, -0.2, 0], rpy: [0, 0, 'pi/2']}}
      cog_a: {type: cog, pose: {xyz: [0.12, 0.15, 0], rpy: [0, 0, 0]}}
      cog_b: {type: cog, pose: {xyz: [-0.12, 0.15, 0], rpy: [0, 0, 0]}}
      cog_c: {type: cog, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
models_to_spawn:
  shipping_box_0::box_base:
    models:
      first_rod: {type: rod, pose: {xyz: [0.1, -0.2, 0.04], rpy: [0, 0, 'pi/2']}}
      second_rod: {type: rod, pose: {xyz: [-0.1, -0.2, 0.04], rpy: [0, 0, 'pi/2']}}
      first_cog: {type: cog, pose: {xyz: [0.12, 0.15, 0.04], rpy: [0, 0, 0]}}
      second_cog: {type: cog, pose: {xyz: [-0.12, 0.15, 0.04], rpy: [0, 0, 0]}}
      off_cog: {type: cog, pose: {xyz: [0.0, 0.05, 0.04], rpy: [0, 0, 0]}}
