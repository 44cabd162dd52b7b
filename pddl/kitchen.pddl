; The kitchen cleanup domain: what the robot may do after an abort, what
; "safe" means, where each thing belongs, and what each step costs. This file
; is the single statement of the safety and placement rules: the planner plans
; to the safe-* atoms, and the verifier (planning/safety.py) and the
; explanations (planning/explain.py) evaluate these same derived predicates.
;
; Type hierarchy as in Has, Groza, Pomarlan, "Handling abort commands for
; household kitchen robots", with two additions: `fixture` groups the immobile
; places the robot can stand at and put things into (storages, devices, trash
; cans), and `level` numbers the slots of a container (capacity, below).
; `floor` holds dropped items but is never a place to put anything.
;
; Where things belong (the paper put them into an arbitrary storage):
;   rank 0  the scene's own `store_in:` choice for the item, if any;
;   rank 1  its category's place: perishables in the fridge, utensils (knives,
;           cutlery) in the drawer, vessels and cookware in the cabinet, pantry
;           goods (nonperishables) in the cabinet or a pantry, disposables in
;           the trash;
;   rank 2  the next best: utensils in the cabinet, cookware in the drawer,
;           vessels in a pantry, disposables in the cabinet or a pantry;
;   rank 3  the fallback: the counter, for everything; the only place of an
;           `unknown` item (one nothing could classify): set down on a counter,
;           which is safe for anything. The verifier still names such an item
;           as a violation (planning/safety.py): the cleanup did its best, but
;           nobody knows where the thing belongs.
; A vessel holding perishables may also stay in the fridge with them, and a
; nonperishable sharing such a vessel too (the paper's rule). Fixture roles
; (role-fridge, role-drawer, ...) are stated by the mapper from the fixtures'
; kinds, never from their names. A thing is put away (stowed) when it is in a
; place of some rank and no place of a better rank has room: with a full
; fridge an onion on the counter is put away, with room in the fridge it is
; not. Nothing is put where no rank allows it: a knife never enters the
; fridge, nothing enters the oven unless `store_in:` says so (or it is hot
; cookware, below).
;
; Heat: a hot item (above 50 C, stated by the mapper from the snapshot's
; temperatures as (hot ?x)) has no place of rank 0, 1 or 2 but one: hot
; cookware goes back into an oven (bakes ?f). So it never enters the fridge, a
; cabinet, a drawer, a pantry or the trash; the counter (rank 3) is where
; anything else hot is set down to cool, which the verifier names (it is not
; put away yet). Cookware in or on an oven (a tray in its cavity, a pan on its
; hob: AbeSim's oven bakes and fries) is where it is used, so it is put away
; there (in-its-oven): a finished bake leaves the tray in the switched-off,
; closed oven. Cold cookware is still never carried into an oven. Hot food in
; such cookware stays in it (cooling-in-oven), rather than being tipped out
; onto the counter; the verifier names it (a perishable belongs in the fridge).
;
; Capacity counts what rests directly in a fixture (a bowl is one thing,
; whatever is in it). A fixture the cleanup could overfill has numbered slots
; lvl-1 .. lvl-cap, (filled ?f ?k) for the first k taken; putting in fills the
; next slot and taking out empties the last, by conditional effects over one
; level variable, so the actions keep their names and arities. (room ?f) is
; "slot cap is free". Slots cost grounding and search time (a 20-slot counter
; in every put), so the mapper gives them only to fixtures a cleanup may fill
; (planning/mapper.py); the others are (uncapped ...), and planning.check
; counts every fixture's contents along a plan, so an uncapped one that a
; plan would overfill is caught, and counted in a second attempt. Things are
; put only into fixtures, never into vessels.
;
; The robot stands at one fixture, (robot-at ?f), and reaches what is in or on
; it (through open doors), or held, or dropped near it. `navigate` walks,
; costing (travel-cost ?from ?to): 2 plus one per tenth of a metre, from the
; scene's layout. A grasp or a placing costs 4, opening or closing a door 5, a
; switch 3.
;
; Two hands: pick-left/pick-right hold an item in one hand, put-left/put-right
; put it down where the robot stands. Opening, closing and switching need a
; free hand, so a cleanup that carries two things at once must open the doors
; first. Nothing is ever dropped. (The paper's `move ?x ?from ?to`, grasp
; and place in one step, is gone: with the robot's position it grounds to
; items x fixtures x fixtures operators, 5778 of 8198 at 50 items, measured.)
;
; Goals are ground atoms only: one safe-* atom per in-scope item (by type),
; safe-clopenable / safe-device per clopenable fixture, and (hands-empty).
; Only (in-scope ?x) items may be moved; whatever is inside a moved item
; travels with it, so the mapper puts the contents of scoped items in scope.
;
; Two encodings keep Fast Downward's heuristics small; both were measured
; (4.5 GB and a timeout at 10 items otherwise). Its relaxation negates every
; derived predicate used negatively, exactly, over all values of the
; variables involved: so the hands are basic facts (left-free, right-free)
; kept by the actions, not "no (holding-left ?x)", and the placement rules
; place0..place3 (which depend on static facts only) are evaluated by the
; mapper and stated as the basic facts rank0..rank3 that `stowed` negates.
;
; Requirements: the `pddl` library insists on :typing, :disjunctive-preconditions,
; :equality, :existential-preconditions, :conditional-effects and :action-costs
; (and on :numeric-fluents, which Fast Downward rejects: planning/domain.py
; adds it for the library only); :strips, :negative-preconditions and
; :derived-predicates are declared because the domain uses them.

(define (domain kitchen)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :equality :existential-preconditions :universal-preconditions
                 :conditional-effects :derived-predicates :action-costs)

  (:types
    locatable level - object
    container utensil food disposable unknown - locatable
    vessel fixture floor - container
    storage trash_can - fixture
    clopenable notclopenablestorage - storage
    device fridge clopenablestorage - clopenable
    perishable nonperishable - food)

  (:predicates
    ; --- basic facts, read from the world snapshot ---
    (at ?x - locatable ?c - container)     ; ?x rests directly in or on ?c
    (holding-left ?x - locatable)
    (holding-right ?x - locatable)
    (left-free)                            ; the left hand holds nothing
    (right-free)
    (opened ?c - clopenable)               ; the door is not closed
    (ajar ?c - clopenable)                 ; a door left between shut and open (an abort stopped it): neither safe nor reachable through
    (turned-on ?d - device)
    (robot-at ?f - fixture)                ; the fixture the robot stands at
    (filled ?c - container ?k - level)     ; slot k of a counted fixture is taken
    ; --- static facts, stated by the mapper ---
    (immobile ?x - locatable)              ; fixtures
    (in-scope ?x - locatable)              ; only these items may be moved
    (next ?j - level ?k - level)           ; k = j + 1
    (first-level ?k - level)               ; lvl-1
    (top-level ?k - level)                 ; the highest slot number of the problem
    (cap-level ?c - container ?k - level)  ; k = the capacity of ?c
    (uncapped ?c - container)              ; the cleanup cannot overfill ?c: no slots
    (dropped-near ?x - locatable ?f - fixture) ; ?x lies on the floor nearest to ?f
    (role-fridge ?f - fixture)             ; roles, from the fixture's kind
    (role-drawer ?f - fixture)
    (role-cabinet ?f - fixture)
    (role-pantry ?f - fixture)
    (role-counter ?f - fixture)
    (role-trash ?f - fixture)
    (cookware ?x - locatable)              ; a utensil or vessel to cook in (a baking tray)
    (store-in ?x - locatable ?f - fixture) ; the scene's own choice for ?x
    (rank0 ?x - locatable ?f - fixture)    ; = place0 .. place3, as the mapper evaluated them
    (rank1 ?x - locatable ?f - fixture)
    (rank2 ?x - locatable ?f - fixture)
    (rank3 ?x - locatable ?f - fixture)
    (hot ?x - locatable)                   ; above 50 C in the snapshot
    (bakes ?f - fixture)                   ; an oven: what cookware is heated in and on
    ; --- derived: hands ---
    (robot-can-grasp)                      ; at least one hand is free
    (hands-empty)
    ; --- derived: where things are ---
    (transitive-at ?x - locatable ?c - container)  ; in ?c, directly or through nested containers
    (near ?c - container)                  ; ?c is, or is in, the robot's fixture, or held
    (within-reach ?x - locatable)          ; ?x is in or on something near, or dropped nearby
    (reachable ?c - container)             ; things can be taken out of ?c
    (placeable ?f - fixture)               ; things can be put into ?f
    (powered ?c - clopenable)              ; a device that is on
    (in-storage ?x - locatable)            ; transitively in a (not)clopenable storage
    (in-fridge ?x - locatable)             ; transitively in a fridge
    (holds-perishable ?v - vessel)         ; a perishable is (transitively) in ?v
    ; --- derived: capacity ---
    (next-slot ?c - container ?k - level)  ; the slot a thing put into ?c takes
    (last-slot ?c - container ?k - level)  ; the slot a thing taken out of ?c frees
    (room ?c - container)                  ; ?c has room for one more thing
    ; --- derived: where things belong ---
    (place0 ?x - locatable ?f - fixture)   ; rank 0: store_in
    (place1 ?x - locatable ?f - fixture)   ; rank 1: the category's place
    (place2 ?x - locatable ?f - fixture)   ; rank 2: the next best
    (place3 ?x - locatable ?f - fixture)   ; rank 3: the fallback (counter)
    (cold-vessel ?x - locatable ?f - fixture) ; a vessel with perishables, and a fridge
    (in-its-oven ?x - locatable)           ; cookware in or on an oven
    (cooling-in-oven ?x - locatable)       ; hot, in cookware in or on an oven
    (acceptable ?x - locatable ?f - fixture) ; some rank (or the cold-vessel rule) allows it
    (free0 ?x - locatable)                 ; some rank-0 place of ?x has room
    (free1 ?x - locatable)
    (free2 ?x - locatable)
    (stowed ?x - locatable)                ; in the best of its places that had room
    ; --- derived: the safety rules (goal atoms) ---
    (safe-perishable ?p - perishable)
    (safe-nonperishable ?n - nonperishable)
    (safe-utensil ?u - utensil)
    (safe-vessel ?v - vessel)
    (safe-disposable ?d - disposable)
    (safe-unknown ?u - unknown)
    (safe-clopenable ?c - clopenable)
    (safe-device ?d - device))

  (:functions
    (total-cost) - number
    (travel-cost ?from - fixture ?to - fixture) - number) ; walking from ?from to ?to

  ; ------------------------------------------------------------------ hands

  (:derived (robot-can-grasp) (or (left-free) (right-free)))
  (:derived (hands-empty) (and (left-free) (right-free)))

  ; ------------------------------------------------------------- locations

  ; Held items have no `at`, so nothing held (nor inside something held) is
  ; transitively anywhere: held items are never safe.
  (:derived (transitive-at ?x - locatable ?c - container)
    (or (at ?x ?c)
        (exists (?mid - container) (and (at ?x ?mid) (transitive-at ?mid ?c)))))

  ; Recursive on purpose: the heuristics never need its negation.
  (:derived (near ?c - container)
    (or (exists (?f - fixture) (and (= ?c ?f) (robot-at ?f)))
        (exists (?m - container) (and (at ?c ?m) (near ?m)))
        (exists (?f - fixture ?fl - floor) (and (at ?c ?fl) (robot-at ?f) (dropped-near ?c ?f)))
        (holding-left ?c)
        (holding-right ?c)))

  (:derived (within-reach ?x - locatable)
    (or (exists (?c - container) (and (at ?x ?c) (near ?c)))
        (exists (?f - fixture ?fl - floor)
          (and (at ?x ?fl) (robot-at ?f) (dropped-near ?x ?f)))))

  (:derived (powered ?c - clopenable)
    (exists (?d - device) (and (= ?c ?d) (turned-on ?d))))

  ; Reachability, stated positively so that the planner's heuristics see that
  ; opening a door is what makes its contents reachable (Fast Downward
  ; relaxes a negated recursive axiom to "free"). A fixture without a door is
  ; reachable, a clopenable only when open, a device only when also off; an
  ; item in a reachable container, or held, is reachable. So a bowl in a
  ; closed cabinet is unreachable, an apple in that bowl too, and nothing is
  ; taken out of an oven that is on.
  (:derived (reachable ?c - container)
    (or (exists (?k - clopenablestorage) (and (= ?c ?k) (opened ?k)))
        (exists (?k - fridge) (and (= ?c ?k) (opened ?k)))
        (exists (?d - device) (and (= ?c ?d) (opened ?d) (not (turned-on ?d))))
        (exists (?s - notclopenablestorage) (= ?c ?s))
        (exists (?t - trash_can) (= ?c ?t))
        (exists (?f - floor) (= ?c ?f))
        (holding-left ?c)
        (holding-right ?c)
        (exists (?m - container) (and (at ?c ?m) (reachable ?m)))))

  ; Where things may be put: an open door, not into a device that is on, and
  ; never on the floor (the floor is no fixture).
  (:derived (placeable ?f - fixture)
    (or (exists (?k - clopenablestorage) (and (= ?f ?k) (opened ?k)))
        (exists (?k - fridge) (and (= ?f ?k) (opened ?k)))
        (exists (?d - device) (and (= ?f ?d) (opened ?d) (not (turned-on ?d))))
        (exists (?s - notclopenablestorage) (= ?f ?s))
        (exists (?t - trash_can) (= ?f ?t))))

  (:derived (in-storage ?x - locatable)
    (or (exists (?s - clopenablestorage) (transitive-at ?x ?s))
        (exists (?s - notclopenablestorage) (transitive-at ?x ?s))))

  (:derived (in-fridge ?x - locatable)
    (exists (?f - fridge) (transitive-at ?x ?f)))

  (:derived (holds-perishable ?v - vessel)
    (exists (?p - perishable) (transitive-at ?p ?v)))

  ; -------------------------------------------------------------- capacity

  (:derived (next-slot ?c - container ?k - level)
    (and (not (filled ?c ?k))
         (or (first-level ?k)
             (exists (?j - level) (and (next ?j ?k) (filled ?c ?j))))))

  (:derived (last-slot ?c - container ?k - level)
    (and (filled ?c ?k)
         (or (top-level ?k)
             (exists (?j - level) (and (next ?k ?j) (not (filled ?c ?j)))))))

  (:derived (room ?c - container)
    (or (uncapped ?c)
        (exists (?k - level) (and (cap-level ?c ?k) (not (filled ?c ?k))))))

  ; ------------------------------------------------------ where things belong

  ; The placement rules. They depend on static facts only: the mapper
  ; evaluates them (planning.evaluator, these formulas) and states the result
  ; as rank0..rank3, which the rest of the domain uses (see the top).
  (:derived (place0 ?x - locatable ?f - fixture) (and (store-in ?x ?f) (not (hot ?x))))

  (:derived (place1 ?x - locatable ?f - fixture)
    (or (and (not (hot ?x))
             (or (exists (?p - perishable) (and (= ?x ?p) (role-fridge ?f)))
                 (exists (?u - utensil) (and (= ?x ?u) (not (cookware ?u)) (role-drawer ?f)))
                 (and (cookware ?x) (role-cabinet ?f))
                 (exists (?v - vessel) (and (= ?x ?v) (role-cabinet ?f)))
                 (exists (?n - nonperishable)
                   (and (= ?x ?n) (or (role-cabinet ?f) (role-pantry ?f))))
                 (exists (?d - disposable) (and (= ?x ?d) (role-trash ?f)))))
        (and (hot ?x) (cookware ?x) (bakes ?f))))

  (:derived (place2 ?x - locatable ?f - fixture)
    (and (not (hot ?x))
         (or (exists (?u - utensil) (and (= ?x ?u) (not (cookware ?u)) (role-cabinet ?f)))
             (and (cookware ?x) (role-drawer ?f))
             (exists (?v - vessel) (and (= ?x ?v) (not (cookware ?v)) (role-pantry ?f)))
             (exists (?d - disposable)
               (and (= ?x ?d) (or (role-cabinet ?f) (role-pantry ?f)))))))

  (:derived (place3 ?x - locatable ?f - fixture)
    (and (not (immobile ?x)) (role-counter ?f)))

  ; Depends on where the perishables are, so it is no static rank.
  (:derived (cold-vessel ?x - locatable ?f - fixture)
    (exists (?v - vessel)
      (and (= ?x ?v) (not (hot ?v)) (holds-perishable ?v) (role-fridge ?f))))

  ; Where it is used: cookware in or on an oven (heat, at the top).
  (:derived (in-its-oven ?x - locatable)
    (exists (?f - fixture) (and (cookware ?x) (bakes ?f) (transitive-at ?x ?f))))

  ; Hot, in such cookware: left where it cooked (the verifier names it).
  (:derived (cooling-in-oven ?x - locatable)
    (and (hot ?x) (exists (?v - vessel) (and (in-its-oven ?v) (transitive-at ?x ?v)))))

  (:derived (acceptable ?x - locatable ?f - fixture)
    (or (rank0 ?x ?f) (rank1 ?x ?f) (rank2 ?x ?f) (rank3 ?x ?f) (cold-vessel ?x ?f)))

  (:derived (free0 ?x - locatable) (exists (?f - fixture) (and (rank0 ?x ?f) (room ?f))))
  (:derived (free1 ?x - locatable) (exists (?f - fixture) (and (rank1 ?x ?f) (room ?f))))
  (:derived (free2 ?x - locatable) (exists (?f - fixture) (and (rank2 ?x ?f) (room ?f))))

  ; Put away: in a place of the best rank that has room (a full fridge makes
  ; the counter right for an onion; a fridge with room does not).
  (:derived (stowed ?x - locatable)
    (or (exists (?f - fixture) (and (rank0 ?x ?f) (transitive-at ?x ?f)))
        (and (not (free0 ?x))
             (exists (?f - fixture) (and (rank1 ?x ?f) (transitive-at ?x ?f))))
        (and (not (free0 ?x)) (not (free1 ?x))
             (exists (?f - fixture) (and (rank2 ?x ?f) (transitive-at ?x ?f))))
        (and (not (free0 ?x)) (not (free1 ?x)) (not (free2 ?x))
             (exists (?f - fixture) (and (rank3 ?x ?f) (transitive-at ?x ?f))))
        (exists (?f - fixture) (and (cold-vessel ?x ?f) (transitive-at ?x ?f)))
        (in-its-oven ?x)
        (cooling-in-oven ?x)))

  ; ------------------------------------------------------------ safety rules

  (:derived (safe-perishable ?p - perishable) (stowed ?p))

  (:derived (safe-nonperishable ?n - nonperishable)
    (or (stowed ?n)
        (exists (?v - vessel ?f - fixture)
          (and (transitive-at ?n ?v) (cold-vessel ?v ?f) (transitive-at ?v ?f)))))

  (:derived (safe-vessel ?v - vessel) (stowed ?v))

  (:derived (safe-utensil ?u - utensil) (stowed ?u))

  (:derived (safe-disposable ?d - disposable) (stowed ?d))

  ; Only rank 3 (a counter) applies to it, so stowed means on a counter.
  (:derived (safe-unknown ?u - unknown) (stowed ?u))

  (:derived (safe-clopenable ?c - clopenable) (and (not (opened ?c)) (not (ajar ?c))))

  (:derived (safe-device ?d - device)
    (and (not (turned-on ?d)) (not (opened ?d)) (not (ajar ?d))))

  ; ---------------------------------------------------------------- actions

  (:action navigate
    :parameters (?from - fixture ?to - fixture)
    :precondition (and (robot-at ?from) (not (= ?from ?to)))
    :effect (and (not (robot-at ?from)) (robot-at ?to)
                 (increase (total-cost) (travel-cost ?from ?to))))

  ; A door opens and closes with a free hand; an oven that is on stays shut.
  (:action open
    :parameters (?c - clopenable)
    :precondition (and (robot-at ?c) (robot-can-grasp) (not (opened ?c)) (not (powered ?c)))
    :effect (and (opened ?c) (not (ajar ?c)) (increase (total-cost) 5)))

  (:action close
    :parameters (?c - clopenable)
    :precondition (and (robot-at ?c) (robot-can-grasp) (or (opened ?c) (ajar ?c)))
    :effect (and (not (opened ?c)) (not (ajar ?c)) (increase (total-cost) 5)))

  (:action turn-off
    :parameters (?d - device)
    :precondition (and (robot-at ?d) (robot-can-grasp) (turned-on ?d))
    :effect (and (not (turned-on ?d)) (increase (total-cost) 3)))

  ; Take ?x out of ?from (a fixture, a vessel, the floor) into a free hand.
  ; Whatever is inside ?x travels with it.
  (:action pick-left
    :parameters (?x - locatable ?from - container)
    :precondition (and (left-free) (in-scope ?x) (not (immobile ?x)) (at ?x ?from)
                       (reachable ?from) (within-reach ?x))
    :effect (and (holding-left ?x) (not (left-free)) (not (at ?x ?from))
                 (forall (?k - level) (when (last-slot ?from ?k) (not (filled ?from ?k))))
                 (increase (total-cost) 4)))

  (:action pick-right
    :parameters (?x - locatable ?from - container)
    :precondition (and (right-free) (in-scope ?x) (not (immobile ?x)) (at ?x ?from)
                       (reachable ?from) (within-reach ?x))
    :effect (and (holding-right ?x) (not (right-free)) (not (at ?x ?from))
                 (forall (?k - level) (when (last-slot ?from ?k) (not (filled ?from ?k))))
                 (increase (total-cost) 4)))

  ; Put what a hand holds into the fixture the robot stands at, where it may go.
  (:action put-left
    :parameters (?x - locatable ?to - fixture)
    :precondition (and (holding-left ?x) (robot-at ?to) (placeable ?to) (acceptable ?x ?to)
                       (room ?to))
    :effect (and (not (holding-left ?x)) (left-free) (at ?x ?to)
                 (forall (?k - level) (when (next-slot ?to ?k) (filled ?to ?k)))
                 (increase (total-cost) 4)))

  (:action put-right
    :parameters (?x - locatable ?to - fixture)
    :precondition (and (holding-right ?x) (robot-at ?to) (placeable ?to) (acceptable ?x ?to)
                       (room ?to))
    :effect (and (not (holding-right ?x)) (right-free) (at ?x ?to)
                 (forall (?k - level) (when (next-slot ?to ?k) (filled ?to ?k)))
                 (increase (total-cost) 4))))
