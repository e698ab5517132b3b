; LPG-td 1.4 segfaults (rc 139) while parsing this domain: its type "thing" has the undeclared
; supertype "objects" (the crew-planning failure of /work/shared/data/ipc/INDEX.md). Used to test
; that a crashing planner is reported as a result.
(define (domain crashy)
  (:requirements :typing :durative-actions)
  (:types thing - objects)
  (:predicates (ready ?t - thing) (done ?t - thing))
  (:durative-action finish
    :parameters (?t - thing)
    :duration (= ?duration 1)
    :condition (at start (ready ?t))
    :effect (at end (done ?t))))
