; The kitchen cleanup domain: what the robot may do after an abort, and what
; "safe" means. This file is the single statement of the safety rules: the
; planner plans to the safe-* atoms and the verifier (planning/safety.py)
; evaluates these same derived predicates on a fresh snapshot.
;
; Type hierarchy as in Has, Groza, Pomarlan, "Handling abort commands for
; household kitchen robots", plus `floor`: the floor holds dropped items but
; is never a storage, so nothing on it is safe and nothing is put there.
;
; Goals are ground atoms only: one safe-* atom per in-scope item (by type),
; safe-clopenable / safe-device per clopenable fixture, and (hands-empty).
; Only (in-scope ?x) items may be moved; whatever is inside a moved item
; travels with it, so the mapper puts the contents of scoped items in scope.
;
; Requirements: the `pddl` library insists on :typing, :disjunctive-preconditions,
; :equality and :existential-preconditions; it does not check :strips,
; :negative-preconditions or :derived-predicates, which are declared because
; the domain uses them.

(define (domain kitchen)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :equality :existential-preconditions :derived-predicates)

  (:types
    locatable - object
    container utensil food disposable - locatable
    vessel storage trash_can floor - container
    clopenable notclopenablestorage - storage
    device fridge clopenablestorage - clopenable
    perishable nonperishable - food)

  (:predicates
    ; --- basic facts, read from the world snapshot ---
    (at ?x - locatable ?c - container)     ; ?x rests directly in or on ?c
    (holding-left ?x - locatable)
    (holding-right ?x - locatable)
    (opened ?c - clopenable)               ; the door is not closed
    (turned-on ?d - device)
    (immobile ?x - locatable)              ; fixtures
    (in-scope ?x - locatable)              ; static: only these items may be moved
    ; --- derived: hands ---
    (left-free)
    (right-free)
    (robot-can-grasp)                      ; at least one hand is free
    (hands-empty)
    ; --- derived: where things are ---
    (transitive-at ?x - locatable ?c - container)  ; in ?c, directly or through nested containers
    (inside ?y - locatable ?x - locatable) ; transitive-at, for an ?x of any locatable type
    (reachable ?c - container)             ; things can be taken out of ?c
    (placeable ?c - container)             ; things can be put into ?c
    (in-storage ?x - locatable)            ; transitively in a (not)clopenable storage
    (in-fridge ?x - locatable)             ; transitively in a fridge
    (holds-perishable ?v - vessel)         ; a perishable is (transitively) in ?v
    ; --- derived: the safety rules (goal atoms) ---
    (safe-perishable ?p - perishable)
    (safe-nonperishable ?n - nonperishable)
    (safe-utensil ?u - utensil)
    (safe-vessel ?v - vessel)
    (safe-disposable ?d - disposable)
    (safe-clopenable ?c - clopenable)
    (safe-device ?d - device))

  ; ------------------------------------------------------------------ hands

  (:derived (left-free) (not (exists (?x - locatable) (holding-left ?x))))
  (:derived (right-free) (not (exists (?x - locatable) (holding-right ?x))))
  (:derived (robot-can-grasp) (or (left-free) (right-free)))
  (:derived (hands-empty) (and (left-free) (right-free)))

  ; ------------------------------------------------------------- locations

  ; Held items have no `at`, so nothing held (nor inside something held) is
  ; transitively anywhere: held items are never safe.
  (:derived (transitive-at ?x - locatable ?c - container)
    (or (at ?x ?c)
        (exists (?mid - container) (and (at ?x ?mid) (transitive-at ?mid ?c)))))

  ; VAL type-checks every atom, so "is ?to inside the item ?x being placed"
  ; (any locatable) needs this bridge from locatable to container.
  (:derived (inside ?y - locatable ?x - locatable)
    (exists (?c - container) (and (= ?c ?x) (transitive-at ?y ?c))))

  ; Reachability, stated positively so that the planner's heuristics see that
  ; opening a door is what makes its contents reachable (Fast Downward
  ; relaxes a negated recursive axiom to "free"). A fixture without a door is
  ; reachable, a clopenable only when open; an item in a reachable container,
  ; or held, is reachable. So a bowl in a closed cabinet is unreachable, and
  ; an apple in that bowl too. Things are taken only from reachable containers.
  (:derived (reachable ?c - container)
    (or (exists (?k - clopenable) (and (= ?c ?k) (opened ?k)))
        (exists (?s - notclopenablestorage) (= ?c ?s))
        (exists (?t - trash_can) (= ?c ?t))
        (exists (?f - floor) (= ?c ?f))
        (holding-left ?c)
        (holding-right ?c)
        (exists (?m - container) (and (at ?c ?m) (reachable ?m)))))

  ; Where things may be put: reachable, not into a device that is on (nor
  ; into anything inside one), and never on the floor.
  (:derived (placeable ?c - container)
    (or (exists (?k - clopenablestorage) (and (= ?c ?k) (opened ?k)))
        (exists (?k - fridge) (and (= ?c ?k) (opened ?k)))
        (exists (?d - device) (and (= ?c ?d) (opened ?d) (not (turned-on ?d))))
        (exists (?s - notclopenablestorage) (= ?c ?s))
        (exists (?t - trash_can) (= ?c ?t))
        (holding-left ?c)
        (holding-right ?c)
        (exists (?m - container) (and (at ?c ?m) (placeable ?m)))))

  (:derived (in-storage ?x - locatable)
    (or (exists (?s - clopenablestorage) (transitive-at ?x ?s))
        (exists (?s - notclopenablestorage) (transitive-at ?x ?s))))

  (:derived (in-fridge ?x - locatable)
    (exists (?f - fridge) (transitive-at ?x ?f)))

  (:derived (holds-perishable ?v - vessel)
    (exists (?p - perishable) (transitive-at ?p ?v)))

  ; ------------------------------------------------------------ safety rules

  (:derived (safe-perishable ?p - perishable) (in-fridge ?p))

  ; As in the paper: a vessel holding perishables may stay in the fridge with
  ; them, and so may a nonperishable sharing such a vessel.
  (:derived (safe-nonperishable ?n - nonperishable)
    (or (in-storage ?n)
        (and (in-fridge ?n)
             (exists (?v - vessel) (and (transitive-at ?n ?v) (holds-perishable ?v))))))

  (:derived (safe-vessel ?v - vessel)
    (or (in-storage ?v)
        (and (in-fridge ?v) (holds-perishable ?v))))

  (:derived (safe-utensil ?u - utensil) (in-storage ?u))

  (:derived (safe-disposable ?d - disposable)
    (or (in-storage ?d)
        (exists (?t - trash_can) (transitive-at ?d ?t))))

  (:derived (safe-clopenable ?c - clopenable) (not (opened ?c)))

  (:derived (safe-device ?d - device)
    (and (not (turned-on ?d)) (not (opened ?d))))

  ; ---------------------------------------------------------------- actions

  (:action open
    :parameters (?c - clopenable)
    :precondition (and (robot-can-grasp) (not (opened ?c)))
    :effect (opened ?c))

  (:action close
    :parameters (?c - clopenable)
    :precondition (and (robot-can-grasp) (opened ?c))
    :effect (not (opened ?c)))

  (:action turn-off
    :parameters (?d - device)
    :precondition (and (robot-can-grasp) (turned-on ?d))
    :effect (not (turned-on ?d)))

  ; Grasp an item that is not held with a free hand and place it: the hands
  ; end as they began. Whatever is inside ?x travels with it.
  (:action move
    :parameters (?x - locatable ?from - container ?to - container)
    :precondition (and (robot-can-grasp)
                       (in-scope ?x)
                       (not (immobile ?x))
                       (at ?x ?from)
                       (reachable ?from)
                       (placeable ?to)
                       (not (= ?from ?to))
                       (not (= ?x ?to))
                       (not (inside ?to ?x)))
    :effect (and (not (at ?x ?from)) (at ?x ?to)))

  ; Put down what a hand holds.
  (:action put-left
    :parameters (?x - locatable ?to - container)
    :precondition (and (holding-left ?x)
                       (placeable ?to)
                       (not (= ?x ?to))
                       (not (inside ?to ?x)))
    :effect (and (not (holding-left ?x)) (at ?x ?to)))

  (:action put-right
    :parameters (?x - locatable ?to - container)
    :precondition (and (holding-right ?x)
                       (placeable ?to)
                       (not (= ?x ?to))
                       (not (inside ?to ?x)))
    :effect (and (not (holding-right ?x)) (at ?x ?to))))
