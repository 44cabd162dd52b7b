; The paper's first scenario: fetching medium_bowl3 to the counter, aborted
; while the bowl is carried in the right hand; the cabinet is closed again.
; Scope "relevant": the interrupted step names medium_bowl3 only.
; Expected cleanup: put the bowl down in a storage, e.g. on the counter.
(define (problem paper-fetch-bowl)
  (:domain kitchen)
  (:objects
    floor - floor
    kitchen_counter - notclopenablestorage
    kitchen_cabinet drawer - clopenablestorage
    fridge - fridge
    oven - device
    medium_bowl1 medium_bowl2 medium_bowl3 - vessel
    baking_tray cooking_knife whisk - utensil
    sugar_bag - nonperishable
    apple butter onion - perishable)
  (:init
    (immobile kitchen_counter) (immobile kitchen_cabinet) (immobile drawer)
    (immobile fridge) (immobile oven)
    (at medium_bowl1 kitchen_cabinet)
    (at medium_bowl2 kitchen_cabinet)
    (at baking_tray kitchen_cabinet)
    (at sugar_bag kitchen_cabinet)
    (at apple medium_bowl2)
    (at cooking_knife drawer)
    (at whisk drawer)
    (at butter fridge)
    (at onion kitchen_counter)
    (holding-right medium_bowl3)
    (in-scope medium_bowl3))
  (:goal (and
    (safe-vessel medium_bowl3)
    (safe-clopenable drawer)
    (safe-clopenable fridge)
    (safe-clopenable kitchen_cabinet)
    (safe-device oven)
    (hands-empty))))
