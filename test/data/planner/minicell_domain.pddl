; A four-action miniature of the robot cell for the planner tests: one arm, parts in bins,
; one shipping box on a belt. The arm's travel time depends on the box position, which a
; belt move changes at its end (the pattern that makes LPG-td schedule stale durations).
(define (domain minicell)
  (:requirements :typing :durative-actions :fluents)
  (:types arm location part - object
          bin box - location)
  (:predicates
    (arm_at ?a - arm ?l - location)
    (part_at ?p - part ?l - location)
    (holding ?a - arm ?p - part)
    (gripper_free ?a - arm)
    (box_near ?b - box ?n - bin)
    (belt_free))
  (:functions (x_position ?l - location))

  (:durative-action arm_move
    :parameters (?a - arm ?from - location ?to - location)
    :duration (= ?duration (+ 1 (* (- (x_position ?to) (x_position ?from))
                                   (- (x_position ?to) (x_position ?from)))))
    :condition (at start (arm_at ?a ?from))
    :effect (and (at start (not (arm_at ?a ?from)))
                 (at end (arm_at ?a ?to))))

  (:durative-action pick
    :parameters (?a - arm ?p - part ?n - bin)
    :duration (= ?duration 1.5)
    :condition (and (at start (arm_at ?a ?n))
                    (at start (part_at ?p ?n))
                    (at start (gripper_free ?a))
                    (over all (arm_at ?a ?n)))
    :effect (and (at start (not (part_at ?p ?n)))
                 (at start (not (gripper_free ?a)))
                 (at end (holding ?a ?p))))

  (:durative-action place
    :parameters (?a - arm ?p - part ?b - box)
    :duration (= ?duration 1.5)
    :condition (and (at start (arm_at ?a ?b))
                    (at start (holding ?a ?p))
                    (over all (arm_at ?a ?b)))
    :effect (and (at start (not (holding ?a ?p)))
                 (at end (gripper_free ?a))
                 (at end (part_at ?p ?b))))

  (:durative-action belt_move
    :parameters (?b - box ?from - bin ?to - bin)
    :duration (= ?duration 2)
    :condition (and (at start (box_near ?b ?from))
                    (at start (belt_free)))
    :effect (and (at start (not (box_near ?b ?from)))
                 (at start (not (belt_free)))
                 (at end (box_near ?b ?to))
                 (at end (belt_free))
                 (at end (assign (x_position ?b) (x_position ?to))))))
