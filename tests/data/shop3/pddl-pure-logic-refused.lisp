(in-package :shop-user)
;; A pure-logic-domain-mixin takes no method with if-then-else branches: SHOP3 refuses the domain.
(defclass logic-only (pddl-domain pure-logic-domain-mixin) ())
(defdomain (refused :type logic-only)
  ((:types thing)
   (:method (choose ?x)
     first ((red ?x)) ()
     second ((blue ?x)) ())))
(defproblem pr-refused refused ((thing t1) (red t1)) ((choose t1)))
