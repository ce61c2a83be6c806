(in-package :shop-user)
;; A domain class that the file defines from SHOP3's mixins (a pure PDDL domain), :pddl-method with a
;; PDDL precondition (forall over a typed variable) and an empty task list, method names checked
;; unique, goals written into the state and retracted by an internal operator.
(defclass my-pure-domain (pure-logic-domain-mixin pddl-domain) ())
(defdomain (classes :type my-pure-domain :unique-method-names t)
  ((:requirements :typing)
   (:types crate place)
   (:action carry
    :parameters (?c - crate ?from ?to - place)
    :precondition (and (at ?c ?from) (not (= ?from ?to)))
    :effect (and (not (at ?c ?from)) (at ?c ?to)))
   (:op (!!done ?g) :delete ?g)
   (:pddl-method (deliver-all)
     deliver-one
     (wanted ?c ?to)
     (:ordered (deliver ?c ?to) (deliver-all)))
   (:pddl-method (deliver-all)
     all-delivered
     (forall (?c - crate) (not (wanted ?c ?_to)))
     ())
   (:method (deliver ?c ?to)
     move-it
     ((at ?c ?from))
     ((!carry ?c ?from ?to) (:immediate !!done ((wanted ?c ?to)))))))
(defproblem dc-two classes
  ((crate c1) (crate c2) (place p) (place q) (place r) (at c1 p) (at c2 q) (wanted c1 q) (wanted c2 r))
  ((deliver-all)))
(defproblem dc-none classes
  ((crate c1) (place p) (at c1 p))
  ((deliver-all)))
