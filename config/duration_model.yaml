# Duration factors of the planning model (planned = factor x geometric estimate),
# written by scripts/calibrate_durations from executed action durations.
factors:
  ur_move: 1.0186
  ur_pick: 0.8872
  ur_place: 0.9866
  shippingbox_move: 0.9801
  ship_box: 0.9756
samples:
  ur_move: 13
  ur_pick: 36
  ur_place: 36
  shippingbox_move: 12
  ship_box: 3
source: output/kpi.json, /tmp/rt_default/demo_default/kpi.json, /tmp/rt_replan/demo_replan/kpi.json
