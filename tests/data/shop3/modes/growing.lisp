(in-package :shop-user)
;; Written for plev's find-plans modes: a task whose first method recurses without end (each
;; level adds a new fact, so no state repeats).  Depth-first search never returns from the first
;; method; iterative deepening finds the plans of the shallowest depth.

(defdomain growing
  ((:operator (!add ?n) () () ((size ?n)))
   (:operator (!stop ?n) () () () 2)
   (:operator (!halt ?n) () () () 1)

   (:method (grow ?n)
     ((assign ?m (+ ?n 1)))
     ((!add ?m) (grow ?m)))

   (:method (grow ?n)
     ()
     ((!stop ?n)))

   (:method (grow ?n)
     ()
     ((!halt ?n)))))

(defproblem grow-from-zero growing () ((grow 0)))
(defproblem grow-twice growing () ((grow 0) (grow 10)))
