;;;; find-plans with :which, :optimize-cost and :plan-tree, one JSON line per call (plev's own driver;
;;;; loaded after the oracle's dump.lisp, whose oracle-term, oracle-atom and oracle-plan it uses)
(in-package :shop-user)
(defun mo-label (task-name label)
  (let ((index nil) (branch nil))
    (loop for m in (shop::methods shop::*domain* task-name) for i from 0
          do (let ((p (position label (cddr m))))
               (when p (setf index i branch (floor p 3)) (return))))
    (format nil "{\"label\":~a,\"method_index\":~a,\"branch_index\":~a}"
            (if (and (symbolp label) (symbol-package label)) (format nil "~s" (symbol-name label)) "null")
            (if index index "null") (if branch branch "null"))))
(defun mo-tree (node)
  (if (shop::primitive-node-p node)
      (format nil "{\"cost\":~a,\"step\":~a,\"position\":~d}"
              (oracle-atom (shop::primitive-node-cost node)) (oracle-term (shop::primitive-node-task node))
              (shop::primitive-node-position node))
      (let ((task (shop::complex-node-task node)))
        (format nil "{\"task\":~a,\"method\":~a,\"children\":[~{~a~^,~}]}"
                (oracle-term task)
                (if (shop::complex-node-children node)
                    (mo-label (first task) (shop::complex-node-reduction-label node)) "null")
                (mapcar #'mo-tree (shop::complex-node-children node))))))
(defun mo-run (name which optimize tree time-limit &optional retract)
  ;; RETRACT: bind shop::*more-tasks-p* to T, so that SHOP3 undoes every operator's state changes when
  ;; it backtracks (by default it skips that where no alternative is left, and its iterative deepening
  ;; then starts each depth from the state the previous depth ended in)
  (handler-case
      (multiple-value-bind (plans time trees)
          (let ((shop::*more-tasks-p* retract))
            (find-plans name :which which :verbose 0 :time-limit time-limit :optimize-cost optimize :plan-tree tree))
        (declare (ignore time))
        (format t "~&ORACLE {\"problem\":~s,\"which\":\"~(~a~)\",\"optimize_cost\":~a,\"tree\":~a,\"retract\":~a,\"status\":\"complete\",\"plan_count\":~d,\"plans\":[~{~a~^,~}]~a}~%"
                (symbol-name name) which (cond ((eq optimize t) "true") ((null optimize) "false") (t (oracle-atom optimize)))
                (if tree "true" "false") (if retract "true" "false") (length plans) (mapcar #'oracle-plan plans)
                (if tree (format nil ",\"trees\":[~{[~{~a~^,~}]~^,~}]" (mapcar (lambda (f) (mapcar #'mo-tree f)) trees)) "")))
    (error (e)
      (format t "~&ORACLE {\"problem\":~s,\"which\":\"~(~a~)\",\"optimize_cost\":~a,\"tree\":~a,\"retract\":~a,\"status\":\"error\",\"error\":~s,\"plan_count\":0}~%"
              (symbol-name name) which (cond ((eq optimize t) "true") ((null optimize) "false") (t (oracle-atom optimize)))
              (if tree "true" "false") (if retract "true" "false") (remove #\Newline (format nil "~a" e))))))
