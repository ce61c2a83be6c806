(in-package :shop-user)
;; :unique-method-names t: a method label written twice is an error at load in SHOP3.
(defdomain (twice :unique-method-names t)
  ((:operator (!a) () () ())
   (:method (m) same-name () ((!a)))
   (:method (n) same-name () ((!a)))))
(defproblem pu-twice twice () ((m)))
