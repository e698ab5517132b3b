# gear_cli.test's first -f file: an order the second file replaces (its top-level `orders` comes
# later).
time_limit: 120
orders:
  replaced_order:
    announcement_condition: time
    announcement_condition_value: 0.0
    products:
      part_0: {type: disk_part, pose: {xyz: [0.0, 0.0, 0], rpy: [0, 0, 0]}}
