; ARIAC robot cell, reconstructed as printed in section 4.1 of the seed paper.
; Only what the paper leaves out or garbles is filled in (planner-baseline.md section 3):
;  - types ur, location, piece; shippingbox and yellowbox are subtypes of location;
;  - ur_move: only its :effect is printed; parameters, the eq. 4.1 duration and the at-start
;    condition are reconstructed (locations, not yellow boxes, because :init has is_reachable
;    facts whose first argument is a shipping box);
;  - ur_place: missing ')' after :condition, ': condition' -> ':condition', garbled Y term of the
;    duration repaired to the symmetric form of ur_pick;
;  - shippingbox_move: the code-block form of the ordering constraint; stray </pre> tags dropped.
; Known loopholes (overlapping picks, overlapping belt moves, arm riding a moving box, durations
; read from a box position a concurrent move changes) are kept here on purpose; domain.pddl closes them.
(define (domain ariac)
  (:requirements :typing :durative-actions :fluents)
  (:types
    ur location piece - object
    shippingbox yellowbox - location
  )
  (:predicates
    (ur_at ?ur - ur ?location - location)
    (is_ur_available ?ur - ur)
    (is_ur_carry ?ur - ur ?piece - piece)
    (is_reachable ?locationA - location ?locationB - location)
    (is_in ?piece - piece ?location - location)
    (is_precise ?piece - piece ?location - location)
    (shippingbox_at ?shippingbox - shippingbox ?yellowbox - yellowbox)
    (is_different ?shippingbox1 - shippingbox ?shippingbox2 - shippingbox)
  )
  (:functions
    (abs_X_position ?location - location)
    (abs_Y_position ?location - location)
    (yellowbox-position ?yellowbox - yellowbox)
  )

  (:durative-action ur_move
    :parameters (?ur - ur ?from - location ?to - location)
    :duration (= ?duration (+ (+
      (* (- (abs_X_position ?from) (abs_X_position ?to)) (- (abs_X_position ?from) (abs_X_position ?to)))
      (* (- (abs_Y_position ?from) (abs_Y_position ?to)) (- (abs_Y_position ?from) (abs_Y_position ?to))))
      1))
    :condition (and
      (at start (ur_at ?ur ?from))
    )
    :effect (and
      (at end (ur_at ?ur ?to))
      (at start (not (ur_at ?ur ?from)))
    )
  )

  (:durative-action ur_pick
    :parameters (?ur - ur ?locationA - location ?locationB - location ?piece - piece)
    :duration (= ?duration (* (+ (+
      (* (- (abs_X_position ?locationB) (abs_X_position ?locationA)) (- (abs_X_position ?locationB) (abs_X_position ?locationA)))
      (* (- (abs_Y_position ?locationB) (abs_Y_position ?locationA)) (- (abs_Y_position ?locationB) (abs_Y_position ?locationA))))
      1) 1.5))
    :condition (and
      (at start (ur_at ?ur ?locationA))
      (over all (ur_at ?ur ?locationA))
      (at start (is_ur_available ?ur))
      (over all (is_reachable ?locationA ?locationB))
      (at start (is_in ?piece ?locationB))
    )
    :effect (and
      (at end (is_ur_carry ?ur ?piece))
      (at end (not (is_in ?piece ?locationB)))
      (at end (not (is_ur_available ?ur)))
    )
  )

  (:durative-action ur_place
    :parameters (?ur - ur ?locationA - location ?locationB - location ?piece - piece)
    :duration (= ?duration (* (+ (+
      (* (- (abs_X_position ?locationB) (abs_X_position ?locationA)) (- (abs_X_position ?locationB) (abs_X_position ?locationA)))
      (* (- (abs_Y_position ?locationB) (abs_Y_position ?locationA)) (- (abs_Y_position ?locationB) (abs_Y_position ?locationA))))
      1) 1.5))
    :condition (and
      (at start (ur_at ?ur ?locationA))
      (over all (ur_at ?ur ?locationA))
      (at start (is_ur_carry ?ur ?piece))
      (over all (is_reachable ?locationA ?locationB))
    )
    :effect (and
      (at end (not (is_ur_carry ?ur ?piece)))
      (at end (is_in ?piece ?locationB))
      (at end (is_ur_available ?ur))
      (at end (is_precise ?piece ?locationB))
    )
  )

  (:durative-action shippingbox_move
    :parameters (?shippingbox1 - shippingbox ?shippingbox2 - shippingbox
                 ?from - yellowbox ?to - yellowbox ?from2 - yellowbox ?to2 - yellowbox)
    :duration (= ?duration (+ (+
      (* (- (abs_X_position ?from) (abs_X_position ?to)) (- (abs_X_position ?from) (abs_X_position ?to)))
      (* (- (abs_Y_position ?from) (abs_Y_position ?to)) (- (abs_Y_position ?from) (abs_Y_position ?to))))
      1))
    :condition (and
      (at start (shippingbox_at ?shippingbox1 ?from))
      (at start (shippingbox_at ?shippingbox2 ?from2))
      (at start (< (yellowbox-position ?to) (yellowbox-position ?to2)))
      (at start (<= (* (* (- (yellowbox-position ?to) (yellowbox-position ?to2))
                          (- (yellowbox-position ?to2) (yellowbox-position ?to))) -1) 1))
      (at start (is_different ?shippingbox1 ?shippingbox2))
    )
    :effect (and
      (at end (shippingbox_at ?shippingbox1 ?to))
      (at end (not (shippingbox_at ?shippingbox1 ?from)))
      (at end (is_reachable ?to ?shippingbox1))
      (at end (is_reachable ?shippingbox1 ?to))
      (at end (not (is_reachable ?from ?shippingbox1)))
      (at end (not (is_reachable ?shippingbox1 ?from)))
      (at end (shippingbox_at ?shippingbox2 ?to2))
      (at end (not (shippingbox_at ?shippingbox2 ?from2)))
      (at end (is_reachable ?shippingbox2 ?to2))
      (at end (is_reachable ?to2 ?shippingbox2))
      (at end (not (is_reachable ?from2 ?shippingbox2)))
      (at end (not (is_reachable ?shippingbox2 ?from2)))
      (at end (assign (abs_X_position ?shippingbox1) (yellowbox-position ?to)))
      (at end (assign (abs_X_position ?shippingbox2) (yellowbox-position ?to2)))
    )
  )
)
