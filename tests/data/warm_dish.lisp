;;;; warm_dish.lisp -- the warm-dish case of thesis chapter 8: a dish must reach table 1 in time.
;;;; Two ways to deliver it: carefully (tests/data/warm_dish.csv: 35 +- 3 s and 10 +- 4 s, i.e. 45 +- 5 s)
;;;; or in a rush (30 +- 24 s and 10 +- 7 s, i.e. 40 +- 25 s).  Domain and problem in one file.

(defdomain warm_dish
  (
   (:operator (!carry_dish_carefully ?to)
     ((dish_at counter1))
     ((dish_at counter1))
     ((dish_carried ?to)))
   (:operator (!place_dish_gently ?to)
     ((dish_carried ?to))
     ((dish_carried ?to))
     ((dish_at ?to)))
   (:operator (!rush_dish ?to)
     ((dish_at counter1))
     ((dish_at counter1))
     ((dish_carried ?to)))
   (:operator (!place_dish_quickly ?to)
     ((dish_carried ?to))
     ((dish_carried ?to))
     ((dish_at ?to)))
   (:method (serve_warm_dish ?to)
     ()
     ((!carry_dish_carefully ?to) (!place_dish_gently ?to)))
   (:method (serve_warm_dish ?to)
     ()
     ((!rush_dish ?to) (!place_dish_quickly ?to)))))

(defproblem warm_dish_table1 warm_dish
  ((dish_at counter1))
  ((serve_warm_dish table1)))
