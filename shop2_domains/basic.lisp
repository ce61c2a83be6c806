;;;; basic.lisp -- a tiny SHOP2 example for plev's README and `plev find-plans`:
;;;; a robot in the hallway fetches a cup from the kitchen counter to the table.
;;;; Standard SHOP2 only (no extension functions).
;;;;
;;;; Three plans: carry the cup in the right gripper, in the left gripper, or on the tray
;;;; (the tray plan takes two more steps, but leaves both grippers free).

(defdomain basic
  (
   (:- (same ?x ?x) nil)
   (:- (different ?x ?y) ((not (same ?x ?y))))

   (:operator (!move ?from ?to)
     ((at robot ?from)
      (connected ?from ?to))
     ((at robot ?from))
     ((at robot ?to)))

   (:operator (!pick ?object ?gripper ?place)
     ((at robot ?place)
      (on ?object ?place)
      (free ?gripper))
     ((on ?object ?place)
      (free ?gripper))
     ((holding ?gripper ?object)))

   (:operator (!place ?object ?gripper ?place)
     ((at robot ?place)
      (holding ?gripper ?object))
     ((holding ?gripper ?object))
     ((on ?object ?place)
      (free ?gripper)))

   (:operator (!put_on_tray ?object ?gripper)
     ((holding ?gripper ?object)
      (tray-empty))
     ((holding ?gripper ?object)
      (tray-empty))
     ((on-tray ?object)
      (free ?gripper)))

   (:operator (!take_from_tray ?object ?gripper)
     ((on-tray ?object)
      (free ?gripper))
     ((on-tray ?object)
      (free ?gripper))
     ((holding ?gripper ?object)
      (tray-empty)))

   ;; go: stay, or move along one connection
   (:method (go ?to)
     here
     ((at robot ?to))
     ()
     there
     ((at robot ?from)
      (connected ?from ?to))
     ((!move ?from ?to)))

   ;; fetch in a gripper: every free gripper is an alternative
   (:method (fetch ?object ?to)
     in-gripper
     ((on ?object ?from)
      (counter ?from)
      (gripper ?gripper)
      (free ?gripper))
     ((go ?from)
      (!pick ?object ?gripper ?from)
      (go ?to)
      (!place ?object ?gripper ?to)))

   ;; fetch on the tray, with the first gripper of the list
   (:method (fetch ?object ?to)
     on-tray
     ((on ?object ?from)
      (counter ?from)
      (first-gripper ?gripper)
      (free ?gripper))
     ((go ?from)
      (!pick ?object ?gripper ?from)
      (!put_on_tray ?object ?gripper)
      (go ?to)
      (!take_from_tray ?object ?gripper)
      (!place ?object ?gripper ?to)))
   ))

(defproblem fetch_cup basic
  ((at robot hallway)
   (connected hallway kitchen)
   (connected kitchen hallway)
   (connected kitchen dining-room)
   (connected dining-room kitchen)
   (counter kitchen)
   (on cup kitchen)
   (gripper right-gripper)
   (gripper left-gripper)
   (first-gripper right-gripper)
   (free right-gripper)
   (free left-gripper)
   (tray-empty))
  ((fetch cup dining-room)))
