(in-package :shop-user)
;; Written for plev's find-plans modes: travel over a small road graph with a cycle.  A trip is
;; recursive (drive one road, then the rest of the trip) and never revisits a town, so every
;; search is finite; plans differ in length (depth) and in cost (the road's length), and the
;; first plan in depth-first order is neither the shallowest nor the cheapest.

(defdomain routes
  ((:operator (!drive ?from ?to)
     ((at ?from) (road ?from ?to ?km))
     ((at ?from))
     ((at ?to) (visited ?to))
     ?km)
   (:operator (!wait) () () () 0)

   (:method (trip ?to)
     arrived
     ((at ?to))
     ()
     onward
     ((at ?from) (road ?from ?next ?km) (not (visited ?next)))
     ((!drive ?from ?next) (trip ?to)))

   ;; a detour: wait first, then travel (one more step, no more cost)
   (:method (trip ?to)
     patient
     ((at ?from) (not (at ?to)))
     ((!wait) (trip-direct ?to)))

   (:method (trip-direct ?to)
     ((at ?from) (road ?from ?to ?km))
     ((!drive ?from ?to)))))

(defproblem ring routes
  ((at a) (visited a)
   (road a b 4) (road b c 4) (road c d 4) (road a d 20) (road b d 9) (road d a 1) (road c a 2))
  ((trip d)))

(defproblem two-trips routes
  ((at a) (visited a)
   (road a b 3) (road b c 3) (road a c 7) (road c a 1) (road b a 2))
  ((trip c) (trip a)))

(defproblem nowhere routes
  ((at a) (visited a) (road a b 1))
  ((trip z)))
