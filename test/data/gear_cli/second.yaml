# gear_cli.test's second -f file: repeats the top-level `orders` of first.yaml; as in GEAR, this
# value replaces the earlier one.
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      part_0: {type: gear_part, pose: {xyz: [0.1, -0.2, 0], rpy: [0, 0, 0]}}
      part_1: {type: gear_part, pose: {xyz: [-0.1, -0.2, 0], rpy: [0, 0, 0]}}
