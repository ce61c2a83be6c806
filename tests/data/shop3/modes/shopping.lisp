(in-package :shop-user)
;; Written for plev's find-plans modes: three things to buy, each from one of several shops
;; at different prices (integers, a ratio and floats, so that equal totals of different Lisp
;; types occur), plus an optional treat.  27+ plans; branch and bound prunes most of them.

(defdomain shopping
  ((:operator (!buy ?thing ?shop)
     ((sells ?shop ?thing ?price))
     ()
     ((has ?thing))
     ?price)
   (:operator (!treat) () () () 1)

   (:method (buy ?thing)
     ((sells ?shop ?thing ?price))
     ((!buy ?thing ?shop)))

   (:method (shop-for ?a ?b ?c)
     ()
     ((buy ?a) (buy ?b) (buy ?c)))

   (:method (shop-for ?a ?b ?c)
     ()
     ((!treat) (buy ?a) (buy ?b) (buy ?c)))))

(defproblem groceries shopping
  ((sells corner bread 3) (sells market bread 2) (sells mall bread 4)
   (sells corner milk 2) (sells market milk 3) (sells mall milk 1)
   (sells corner eggs 5) (sells market eggs 4) (sells mall eggs 4))
  ((shop-for bread milk eggs)))

(defproblem mixed-types shopping
  ((sells corner bread 2) (sells market bread 2.0) (sells mall bread 3/2)
   (sells corner milk 2) (sells market milk 1.5)
   (sells corner eggs 1) (sells market eggs 1.0))
  ((shop-for bread milk eggs)))

(defproblem free-lunch shopping
  ((sells corner bread 0) (sells market bread 1)
   (sells corner milk 0)
   (sells corner eggs 0) (sells market eggs 0))
  ((shop-for bread milk eggs)))
