# A malformed trial for test_cell_interface.py: an unknown product type in an order.
orders:
  order_0:
    announcement_condition: time
    announcement_condition_value: 0
    products:
      p1: {type: sprocket_part, pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}}
