; Two parts to put into a box that opens at t = 2 s; a far-future TIL stays pending during tests.
(define (problem kb_test_problem)
  (:domain kb_test)
  (:objects
    ur10 - robot
    bin1 bin2 - bin
    box1 - box
    p1 p2 - part)
  (:init
    (robot_at ur10 home)
    (free ur10)
    (part_at p1 bin1)
    (part_at p2 bin2)
    (at 2 (open box1))
    (at 100000 (not (free ur10)))
    (= (distance home bin1) 2)
    (= (distance home bin2) 3)
    (= (distance home box1) 4)
    (= (distance bin1 bin2) 1)
    (= (distance bin2 bin1) 1)
    (= (distance bin1 box1) 2)
    (= (distance box1 bin1) 2)
    (= (distance bin2 box1) 2.5)
    (= (distance box1 bin2) 2.5)
    (= (parts_in box1) 0)
    (= (total_moves) 0))
  (:goal (and
    (part_at p1 box1)
    (part_at p2 box1)
    (not (holding ur10 p1))
    (>= (parts_in box1) 2)))
  (:metric minimize (total-time))
)
