; The paper's second scenario: cutting the onion, aborted once the knife is
; picked up (right hand), on the way to the onion on the counter; the fridge
; is closed. Scope "relevant": the interrupted step names onion and knife.
; Expected cleanup: put the knife in a storage, open the fridge, move the
; onion into it, close the fridge.
(define (problem paper-cut-onion)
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
    (at medium_bowl3 kitchen_cabinet)
    (at baking_tray kitchen_cabinet)
    (at sugar_bag kitchen_cabinet)
    (at apple medium_bowl2)
    (at whisk drawer)
    (at butter fridge)
    (at onion kitchen_counter)
    (holding-right cooking_knife)
    (in-scope cooking_knife)
    (in-scope onion))
  (:goal (and
    (safe-utensil cooking_knife)
    (safe-perishable onion)
    (safe-clopenable drawer)
    (safe-clopenable fridge)
    (safe-clopenable kitchen_cabinet)
    (safe-device oven)
    (hands-empty))))
