; Two racks and a dock, one crane at each, two carts; bring both crates to the dock and seal them.
(define (problem warehouse_shift)
  (:domain warehouse)
  (:objects
    dock1 - dock
    rack1 rack2 - rack
    crane0 crane1 crane2 - crane
    cart1 cart2 - cart
    crate1 crate2 - crate
  )
  (:init
    (crane_at crane0 dock1) (crane_at crane1 rack1) (crane_at crane2 rack2)
    (crane_idle crane0) (crane_idle crane1) (crane_idle crane2)
    (cart_at cart1 dock1) (cart_at cart2 rack2)
    (cart_empty cart1) (cart_empty cart2)
    (crate_at crate1 rack1) (crate_at crate2 rack2)
    (road dock1 rack1) (road rack1 dock1) (road dock1 rack2) (road rack2 dock1)
    (road rack1 rack2) (road rack2 rack1)
    (= (drive_time dock1 rack1) 10) (= (drive_time rack1 dock1) 10)
    (= (drive_time dock1 rack2) 14) (= (drive_time rack2 dock1) 14)
    (= (drive_time rack1 rack2) 5) (= (drive_time rack2 rack1) 5)
    (= (lift_time crane0) 1) (= (lift_time crane1) 1.5) (= (lift_time crane2) 2)
    (= (power crane0) 4) (= (power crane1) 2) (= (power crane2) 3)
    (= (weight crate1) 12) (= (weight crate2) 9)
  )
  (:goal (and
    (crate_at crate1 dock1)
    (crate_at crate2 dock1)
    (sealed crate1)
    (sealed crate2)
  ))
  (:metric minimize (total-time))
)
