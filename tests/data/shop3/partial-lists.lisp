(in-package :shop-user)
;; Lists that an axiom builds head first, (?next . ?rest), while ?rest is still unbound: the caller's
;; variable is bound to the list being built, which a later proof completes (a route through a graph);
;; a method whose head takes the list apart again, (?first . ?rest), and two such lists unified.
(defdomain partial-lists
  ((:- (same ?x ?x) nil)
   (:- (route ?from ?from nil ?_seen) nil)
   (:- (route ?from ?to (?to . nil) ?_seen)
       ((not (same ?from ?to)) (link ?from ?to)))
   (:- (route ?from ?to (?next . ?rest) ?seen)
       ((not (same ?from ?to))
        (not (link ?from ?to))
        (link ?from ?next)
        (not (eval (member '?next '?seen)))
        (route ?next ?to ?rest (?from . ?seen))))
   (:- (both-start ?a (?a . ?x) (?a . ?y)) ((tail-of ?x) (tail-of ?y)))
   (:- (tail-of (?b . ?c)) ((node ?b) (assign ?c nil)))
   (:operator (!step ?from ?to) ((at ?from)) ((at ?from)) ((at ?to)))
   (:operator (!!show ?x) () () ())
   (:method (walk ?_from nil) end () ())
   (:method (walk ?from (?first . ?rest)) one () ((!step ?from ?first) (walk ?first ?rest)))
   (:method (go ?to) by-route ((at ?from) (route ?from ?to ?path nil)) ((!!show ?path) (walk ?from ?path)))
   (:method (pair) pair ((both-start s ?l1 ?l2) (same ?l1 ?l2)) ((!!show ?l1)))))
(defproblem pl-two-hops partial-lists
  ((at a) (link a b) (link b a) (link b c) (link c b) (node a) (node b)) ((go c)))
(defproblem pl-three-hops partial-lists
  ((at a) (link a b) (link b c) (link c d) (link a e) (link e d) (node a)) ((go d)))
(defproblem pl-direct partial-lists
  ((at a) (link a b)) ((go b)))
(defproblem pl-pair partial-lists
  ((node n1) (node n2)) ((pair)))
