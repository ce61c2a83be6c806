;;;; pantry.lisp -- a fuzzing seed made for plev's harness (tests/fuzz): a robot stocks a pantry.
;;;; It touches most of the language on purpose: axioms with or/not/imply and call, forall, assign,
;;;; setof, bagof, :sort-by, :first, :immediate, :unordered, :protection, costs with arithmetic, branch
;;;; labels.  Domain and problem in one file: plev find-plans pantry.lisp pantry.lisp --which all

(defdomain pantry
  (
   (:- (same ?x ?x) nil)
   (:- (reachable ?from ?to) ((or (door ?from ?to) (door ?to ?from))))
   (:- (heavy ?item) ((weight ?item ?w) (call >= ?w 5)))
   (:- (storable ?item ?shelf) ((imply (heavy ?item) (low ?shelf))))

   (:operator (!walk ?from ?to)
     ((at robot ?from) (reachable ?from ?to))
     ((at robot ?from))
     ((at robot ?to))
     (+ 1 (* 0.5 2)))

   (:operator (!grab ?item ?room)
     ((at robot ?room) (in ?item ?room) (hands-free) (weight ?item ?w))
     ((in ?item ?room) (hands-free))
     ((carrying ?item))
     (+ 2 (/ ?w 2)))

   (:operator (!shelve ?item ?shelf)
     ((carrying ?item) (assign ?t (* 3 1.5)))
     ((carrying ?item))
     ((on ?item ?shelf) (hands-free) (:protection (on ?item ?shelf)))
     ?t)

   (:operator (!count ?n)
     ((stock ?old) (assign ?new (+ ?old ?n)))
     ((stock ?old))
     ((stock ?new)
      (forall (?i) ((on ?i pantry-low)) ((counted ?i))))
     (max 1 (min 4 ?n)))

   (:operator (!!note ?what)
     ()
     ()
     ((noted ?what))
     0)

   (:method (go ?to)
     stay
     ((at robot ?to))
     ()
     walk
     ((at robot ?from) (reachable ?from ?to) (not (same ?from ?to)))
     ((!walk ?from ?to)))

   (:method (stock ?item)
     low-shelf
     (:sort-by ?d #'< ((in ?item ?room) (storable ?item ?shelf) (distance ?shelf ?d)))
     ((go ?room) (!grab ?item ?room) (go pantry) (!shelve ?item ?shelf) (:immediate !!note ?item))
     any-shelf
     (:first (in ?item ?room) (shelf ?shelf))
     (:ordered (go ?room) (!grab ?item ?room) (go pantry) (!shelve ?item ?shelf)))

   (:method (stock-all)
     ((forall (?i) ((item ?i)) ((weight ?i ?w))))
     (:unordered (stock flour) (stock rice))
     ()
     ((!count 0)))

   (:method (finish)
     ((setof ?i (on ?i ?s) ?all) (assign ?n (length '?all)))
     ((!count ?n))
     ((bagof ?i (item ?i) ?items))
     ((!!note ?items)))
   ))

(defproblem stock_pantry pantry
  ((at robot hall)
   (door hall kitchen)
   (door kitchen pantry)
   (door hall pantry)
   (item flour) (item rice)
   (in flour kitchen)
   (in rice hall)
   (weight flour 6)
   (weight rice 2)
   (shelf pantry-low) (shelf pantry-high)
   (low pantry-low)
   (distance pantry-low 1) (distance pantry-high 2.5)
   (hands-free)
   (stock 10))
  ((stock-all) (finish)))
