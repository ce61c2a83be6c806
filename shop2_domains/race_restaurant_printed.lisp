;;;; race_restaurant_printed.lisp -- the RACE restaurant domain of Einig (2015), "Plan Evaluator (PlEv)",
;;;; with Appendix A's bookkeeping as printed: every base motion mints a new RobotAt instance,
;;;; placing an object on the tray a new On instance, picking one up a new Holding instance
;;;; (Listings A.6-A.8), each named with a counter kept in the state as (CNT ?cnt).
;;;;
;;;; RACE's new_constant and inc_cnt were extensions of its SHOP2; here they are ordinary Lisp
;;;; helpers defined in this file, so the file runs in stock SHOP3 and in plev (docs/lisp.md):
;;;;   (assign ?newOn (new_constant 'On ?cnt))    in place of   (new_constant ?newOn On ?cnt)
;;;;   (assign ?cntn (inc_cnt ?cnt))              in place of   (inc_cnt ?cntn ?cnt)
;;;; The shipped problems (problems/*.lisp) hold no CNT fact: the axiom current_cnt reads an absent
;;;; counter as 0, and deleting the absent (CNT 0) changes nothing.
;;;;
;;;; Everything else (methods, axioms, posture operators, the differences from the printed
;;;; listings and why) is race_restaurant.lisp's, which see.  The printed listings also re-mint
;;;; the arm posture in A.6/A.7 (an ArmToSidePosture replaced by a new ArmToSidePosture); as in
;;;; race_restaurant.lisp the posture stays the constant ARMTOSIDEPOSTURE, since a new instance of
;;;; the same class changes no precondition.  The domain keeps the name race_restaurant, which the
;;;; problem files name (SHOP3 finds a problem's domain by that name).
;;;;
;;;; Minted names (ROBOTAT-1, ON-2, HOLDING-3 ...) never appear in a plan step, so the plans are
;;;; those of race_restaurant.lisp (tests/test_printed_domain.py checks it on every problem).

(defun new_constant (class cnt)
  "A new instance of CLASS, named after the class and the counter: (new_constant 'On 3) is ON-3."
  (intern (format nil "~a-~a" class cnt)))

(defun inc_cnt (cnt)
  "The next value of the counter."
  (+ cnt 1))

(defdomain race_restaurant
  (

   ;; ------------------------------------------------------------------------------------------
   ;; Axioms
   ;; ------------------------------------------------------------------------------------------

   (:- (same ?x ?x) nil)
   (:- (different ?x ?y) ((not (same ?x ?y))))

   ;; The counter of minted instances (Listings A.6-A.8): the CNT fact, or 0 before the first.
   (:- (current_cnt ?cnt) ((CNT ?cnt)) ((assign ?cnt 0)))

   ;; Listing A.1
   (:- (robot_in_same_room ?to)
       ((Instance RobotAt ?robotat)
        (HasRobot ?robotat trixi1)
        (HasArea ?robotat ?robotArea)
        (HasRoom ?robotArea ?robotRoom)
        (HasRoom ?to ?robotRoom)))

   ;; ------------------------------------------------------------------------------------------
   ;; A.1 / A.2  Traversing doors
   ;; ------------------------------------------------------------------------------------------

   (:method (drive_to ?to)
     ((not (robot_in_same_room ?to)))
     ((drive_robot_through_door ?to))
     ((robot_in_same_room ?to))
     ((drive_robot ?to)))

   (:method (drive_robot_through_door ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (HasRoom ?robotArea ?fromRoom)
      (HasRoom ?to ?toRoom)
      (Instance Door ?door)
      (HasArea ?door ?preDoorAreaTo)
      (HasArea ?door ?preDoorAreaFrom)
      (Instance PreDoorArea ?preDoorAreaTo)
      (Instance PreDoorArea ?preDoorAreaFrom)
      (HasRoom ?preDoorAreaTo ?toRoom)
      (HasRoom ?preDoorAreaFrom ?fromRoom))
     ((drive_robot ?preDoorAreaFrom)
      (traverse_door ?preDoorAreaFrom ?door ?preDoorAreaTo)
      (drive_robot ?to)))

   ;; A narrow door needs the driving posture: arms tucked and torso lowered (chapter 3.2).
   (:method (traverse_door ?from ?door ?to)
     ((HasDoorProperty ?door wide))
     ((drive_robot ?to))
     ((HasDoorProperty ?door narrow))
     ((torso_assume_driving_pose)
      (:immediate arms_assume_driving_pose)
      (drive_robot ?to)))

   ;; ------------------------------------------------------------------------------------------
   ;; A.4  Driving the robot (the modified methods; A.3's originals are replaced by them)
   ;; ------------------------------------------------------------------------------------------

   ;; A.4 lines 1-10: from an arbitrary area, slowly, without the torso driving posture.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (not (Instance ManipulationArea ?robotArea)))
     ((arms_assume_driving_pose)
      (:immediate !move_base_param ?to slow ?robotArea)))

   ;; A.4 lines 11-27: from an arbitrary area with an object on the tray: clear the tray first.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (not (Instance ManipulationArea ?robotArea))
      (Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Speed ?speed))
     ((torso_assume_driving_pose)
      (:immediate clear_tray)
      (:immediate arms_assume_driving_pose)
      (:immediate !move_base_param ?to ?speed ?robotArea)))

   ;; A.4 lines 28-44: from an arbitrary area, tray empty: assume the driving posture.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (not (Instance ManipulationArea ?robotArea))
      (not ((Instance TrayArea ?trayArea)
            (Instance On ?trayOn)
            (HasArea ?trayOn ?trayArea)
            (HasPhysicalEntity ?trayOn ?otherObject)))
      (Instance Speed ?speed))
     ((torso_assume_driving_pose)
      (:immediate arms_assume_driving_pose)
      (:immediate !move_base_param ?to ?speed ?robotArea)))

   ;; A.4 lines 45-57: from a manipulation area, slowly, without the torso driving posture.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (Instance ManipulationArea ?robotArea)
      (HasPreManipulationArea ?robotArea ?preArea))
     ((!move_base_blind ?preArea ?robotArea)
      (:immediate arms_assume_driving_pose)
      (:immediate !move_base_param ?to slow ?preArea)))

   ;; A.4 lines 58-76: from a manipulation area with an object on the tray.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (Instance ManipulationArea ?robotArea)
      (HasPreManipulationArea ?robotArea ?preArea)
      (Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Speed ?speed))
     ((!move_base_blind ?preArea ?robotArea)
      (:immediate clear_tray)
      (:immediate torso_assume_driving_pose)
      (:immediate arms_assume_driving_pose)
      (:immediate !move_base_param ?to ?speed ?preArea)))

   ;; A.4 lines 77-95: from a manipulation area, tray empty.
   (:method (drive_robot ?to)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (different ?robotArea ?to)
      (Instance ManipulationArea ?robotArea)
      (HasPreManipulationArea ?robotArea ?preArea)
      (not ((Instance TrayArea ?trayArea)
            (Instance On ?trayOn)
            (HasArea ?trayOn ?trayArea)
            (HasPhysicalEntity ?trayOn ?otherObject)))
      (Instance Speed ?speed))
     ((!move_base_blind ?preArea ?robotArea)
      (:immediate torso_assume_driving_pose)
      (:immediate arms_assume_driving_pose)
      (:immediate !move_base_param ?to ?speed ?preArea)))

   ;; ------------------------------------------------------------------------------------------
   ;; Driving postures (not printed in the thesis)
   ;; ------------------------------------------------------------------------------------------

   ;; Lower the torso unless it is down.  An arm holding an object is brought into the carry
   ;; posture first, so that the object is clear of the tray while the torso goes down
   ;; (Listings B.56 and 7.2 print the carry posture before the torso).
   (:method (torso_assume_driving_pose)
     already-down
     ((Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoDownPosture ?torsoposture))
     ()
     hands-empty
     ((not ((Instance Holding ?holding)
            (HasPassiveObject ?holding ?object))))
     ((!move_torso TorsoDownPosture))
     arms-carrying
     ((not ((Instance Arm ?arm)
            (HasArmPosture ?arm ?armposture)
            (not (Instance ArmCarryPosture ?armposture)))))
     ((!move_torso TorsoDownPosture))
     carry-first
     ()
     ((!move_arms_to_carryposture)
      (!move_torso TorsoDownPosture)))

   ;; Arms in the driving posture: tucked when the grippers are empty, the carry posture when
   ;; the robot holds an object.
   (:method (arms_assume_driving_pose)
     hands-empty
     ((not ((Instance Holding ?holding)
            (HasPassiveObject ?holding ?object))))
     ((assume_arms_tucked))
     arms-carrying
     ((not ((Instance Arm ?arm)
            (HasArmPosture ?arm ?armposture)
            (not (Instance ArmCarryPosture ?armposture)))))
     ()
     carry
     ()
     ((!move_arms_to_carryposture)))

   (:method (assume_arms_tucked)
     tucked
     ((not ((Instance Arm ?arm)
            (HasArmPosture ?arm ?armposture)
            (not (Instance ArmTuckedPosture ?armposture)))))
     ()
     tuck
     ()
     ((!tuck_arms ArmTuckedPosture ArmTuckedPosture)))

   ;; Arm at the side and torso up, as !pick_from_tray and !place_on_tray need them.
   (:method (prepare_arm_for_manipulation ?arm)
     ready
     ((HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture))
     ()
     torso-down
     ((HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture))
     ((!move_torso TorsoUpPosture))
     arm-not-at-side
     ((Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture))
     ((!move_arm_to_side ?arm))
     both
     ()
     ((!move_arm_to_side ?arm)
      (!move_torso TorsoUpPosture)))

   ;; ------------------------------------------------------------------------------------------
   ;; A.5  Clearing the tray
   ;; ------------------------------------------------------------------------------------------

   (:method (clear_tray)
     ;; arm not at the side, torso not up
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject)))
      (HasArmPosture ?arm ?armposture)
      (not (Instance ArmToSidePosture ?armposture))
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (not (Instance TorsoUpPosture ?torsoposture))
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype pick_from_tray)))
     ((!move_torso TorsoUpPosture)
      (!move_arm_to_side ?arm)
      (!pick_from_tray ?object ?arm))
     ;; arm not at the side, torso up
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject)))
      (HasArmPosture ?arm ?armposture)
      (not (Instance ArmToSidePosture ?armposture))
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture)
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype pick_from_tray)))
     ((!move_arm_to_side ?arm)
      (!pick_from_tray ?object ?arm))
     ;; arm at the side, torso not up
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject)))
      (HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (not (Instance TorsoUpPosture ?torsoposture))
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype pick_from_tray)))
     ((!move_torso TorsoUpPosture)
      (!pick_from_tray ?object ?arm))
     ;; arm at the side, torso up
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject)))
      (HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture)
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype pick_from_tray)))
     ((!pick_from_tray ?object ?arm))
     ;; the object is not on a tray area: nothing to do
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (not (Instance TrayArea ?trayArea)))
     ())

   ;; ------------------------------------------------------------------------------------------
   ;; Pepper mill scenarios (chapter 7.3; top-level tasks not printed in the thesis)
   ;; ------------------------------------------------------------------------------------------

   ;; Arrive at ?to with both hands free, in the same final state whichever way the robot drove:
   ;; an object taken from the tray for a fast drive goes back to its tray area, arms tucked.
   (:method (arrive_with_free_hands ?to)
     tray-loaded
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (Instance TrayArea ?trayArea)
      (HasPhysicalEntity ?on ?object))
     ((drive_to ?to)
      (put_back_on_tray ?object ?trayArea)
      (assume_arms_tucked))
     tray-empty
     ()
     ((drive_to ?to)
      (assume_arms_tucked)))

   (:method (put_back_on_tray ?object ?trayArea)
     not-held
     ((not ((Instance Holding ?holding)
            (HasPassiveObject ?holding ?object))))
     ()
     held
     ((Instance Holding ?holding)
      (HasPassiveObject ?holding ?object)
      (HasGripper ?holding ?gripper)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper))
     ((prepare_arm_for_manipulation ?arm)
      (!place_on_tray ?object ?arm ?trayArea)))

   ;; Serve ?object at ?to: arrive holding it, the arm at the side and the torso up
   ;; (Listings 7.1 and 7.2).
   (:method (serve_object ?object ?to)
     ()
     ((drive_to ?to)
      (hold_for_serving ?object)))

   (:method (hold_for_serving ?object)
     held
     ((Instance Holding ?holding)
      (HasPassiveObject ?holding ?object)
      (HasGripper ?holding ?gripper)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper))
     ((prepare_arm_for_manipulation ?arm))
     on-tray
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (Instance TrayArea ?trayArea)
      (HasPhysicalEntity ?on ?object))
     ((pick_up_from_tray ?object)))

   (:method (pick_up_from_tray ?object)
     ((Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject))))
     ((prepare_arm_for_manipulation ?arm)
      (!pick_from_tray ?object ?arm)))

   ;; ------------------------------------------------------------------------------------------
   ;; Posture operators (not printed in the thesis).  The torso and the arm operators read and
   ;; change only their own facts, so a planner's dependency analysis may run them in parallel.
   ;; ------------------------------------------------------------------------------------------

   (:operator (!move_torso ?posture)
     ((Instance TorsoPosture ?posture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?oldposture)
      (not (HasTorsoPosture ?torso ?posture)))
     ((HasTorsoPosture ?torso ?oldposture))
     ((HasTorsoPosture ?torso ?posture)))

   ;; ?l / ?r: the postures of the left and the right arm (tucked, or untucked to the side).
   ;; Arm actions below the table edge are impossible in a manipulation area (chapter 3), and
   ;; tucking needs empty grippers.
   (:operator (!tuck_arms ?l ?r)
     ((Instance TuckArmsPosture ?l)
      (Instance TuckArmsPosture ?r)
      (Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (not (Instance ManipulationArea ?robotArea))
      (not ((Instance Holding ?holding)
            (HasPassiveObject ?holding ?object)))
      (Instance LeftArm ?leftarm)
      (HasArmPosture ?leftarm ?leftposture)
      (Instance RightArm ?rightarm)
      (HasArmPosture ?rightarm ?rightposture))
     ((HasArmPosture ?leftarm ?leftposture)
      (HasArmPosture ?rightarm ?rightposture))
     ((HasArmPosture ?leftarm ?l)
      (HasArmPosture ?rightarm ?r)))

   (:operator (!move_arms_to_carryposture)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?robotArea)
      (not (Instance ManipulationArea ?robotArea))
      (Instance LeftArm ?leftarm)
      (HasArmPosture ?leftarm ?leftposture)
      (Instance RightArm ?rightarm)
      (HasArmPosture ?rightarm ?rightposture))
     ((HasArmPosture ?leftarm ?leftposture)
      (HasArmPosture ?rightarm ?rightposture))
     ((HasArmPosture ?leftarm ArmCarryPosture)
      (HasArmPosture ?rightarm ArmCarryPosture)))

   (:operator (!move_arm_to_side ?arm)
     ((Instance Arm ?arm)
      (HasArmPosture ?arm ?armposture)
      (not (Instance ArmToSidePosture ?armposture)))
     ((HasArmPosture ?arm ?armposture))
     ((HasArmPosture ?arm ArmToSidePosture)))

   ;; ------------------------------------------------------------------------------------------
   ;; A.6 / A.7  Tray manipulation
   ;; ------------------------------------------------------------------------------------------

   (:operator (!place_on_tray ?object ?arm ?trayArea)
     ((Instance TrayArea ?trayArea)
      (not ((Instance On ?trayOn)
            (HasArea ?trayOn ?trayArea)
            (HasPhysicalEntity ?trayOn ?otherObject)))
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (Instance Holding ?holding)
      (HasGripper ?holding ?gripper)
      (HasPassiveObject ?holding ?object)
      (HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture)
      ;; affordance exceptions
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype place_on_tray))
      ;; assignments
      (current_cnt ?cnt)
      (assign ?newOn (new_constant 'On ?cnt))
      (assign ?cntn (inc_cnt ?cnt)))
     ;; del
     ((Instance Holding ?holding)
      (HasGripper ?holding ?gripper)
      (HasPassiveObject ?holding ?object)
      (CNT ?cnt))
     ;; add
     ((Instance On ?newOn)
      (HasArea ?newOn ?trayArea)
      (HasPhysicalEntity ?newOn ?object)
      (CNT ?cntn)))

   (:operator (!pick_from_tray ?object ?arm)
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (Instance TrayArea ?trayArea)
      (Instance Arm ?arm)
      (HasGripper ?arm ?gripper)
      (not ((Instance Holding ?holding)
            (HasGripper ?holding ?gripper)
            (HasPassiveObject ?holding ?otherObject)))
      (HasArmPosture ?arm ?armposture)
      (Instance ArmToSidePosture ?armposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoUpPosture ?torsoposture)
      ;; affordance exceptions
      (Instance ?objtype ?object)
      (not (hasAffordanceException ?objtype pick_from_tray))
      ;; assignments
      (current_cnt ?cnt)
      (assign ?newHolding (new_constant 'Holding ?cnt))
      (assign ?cntn (inc_cnt ?cnt)))
     ;; del
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object)
      (CNT ?cnt))
     ;; add
     ((Instance Holding ?newHolding)
      (HasGripper ?newHolding ?gripper)
      (HasPassiveObject ?newHolding ?object)
      (CNT ?cntn)))

   ;; ------------------------------------------------------------------------------------------
   ;; A.8  Moving the base
   ;; ------------------------------------------------------------------------------------------

   ;; The original motion (A.3's methods, which this domain no longer uses): always in the
   ;; driving posture.
   (:operator (!move_base ?to ?origin)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (different ?origin ?to)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (Instance TorsoDownPosture ?torsoposture)
      (Instance LeftArm ?leftarm)
      (HasArmPosture ?leftarm ?leftposture)
      (Instance ArmDrivingPosture ?leftposture)
      (Instance RightArm ?rightarm)
      (HasArmPosture ?rightarm ?rightposture)
      (Instance ArmDrivingPosture ?rightposture)
      (current_cnt ?cnt)
      (assign ?newrobotat (new_constant 'RobotAt ?cnt))
      (assign ?cntn (inc_cnt ?cnt)))
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (CNT ?cnt))
     ((Instance RobotAt ?newrobotat)
      (HasRobot ?newrobotat trixi1)
      (HasArea ?newrobotat ?to)
      (CNT ?cntn)))

   ;; Drive from ?origin to ?to at ?speed.  Every drive needs the arms in a driving posture
   ;; (tucked, or the carry posture); a speed that requires the driving posture (FAST) also needs
   ;; the torso down and no object on the tray; a narrow door is passed in the driving posture only.
   (:operator (!move_base_param ?to ?speed ?origin)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (different ?origin ?to)
      (Instance Speed ?speed)
      (Instance LeftArm ?leftarm)
      (HasArmPosture ?leftarm ?leftposture)
      (Instance ArmDrivingPosture ?leftposture)
      (Instance RightArm ?rightarm)
      (HasArmPosture ?rightarm ?rightposture)
      (Instance ArmDrivingPosture ?rightposture)
      (Instance Torso ?torso)
      (HasTorsoPosture ?torso ?torsoposture)
      (imply (SpeedRequiresDrivingPosture ?speed)
             (Instance TorsoDownPosture ?torsoposture))
      (imply (SpeedRequiresDrivingPosture ?speed)
             (not ((Instance TrayArea ?trayArea)
                   (Instance On ?trayOn)
                   (HasArea ?trayOn ?trayArea)
                   (HasPhysicalEntity ?trayOn ?otherObject))))
      ;; no narrow door between ?origin and ?to unless the torso is down
      (not ((Instance Door ?door)
            (HasDoorProperty ?door narrow)
            (HasArea ?door ?origin)
            (HasArea ?door ?to)
            (not (Instance TorsoDownPosture ?torsoposture))))
      (current_cnt ?cnt)
      (assign ?newrobotat (new_constant 'RobotAt ?cnt))
      (assign ?cntn (inc_cnt ?cnt)))
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (CNT ?cnt))
     ((Instance RobotAt ?newrobotat)
      (HasRobot ?newrobotat trixi1)
      (HasArea ?newrobotat ?to)
      (CNT ?cntn)))

   ;; Leave a manipulation area for its premanipulation area without obstacle detection.
   (:operator (!move_base_blind ?to ?origin)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (Instance ManipulationArea ?origin)
      (HasPreManipulationArea ?origin ?to)
      (current_cnt ?cnt)
      (assign ?newrobotat (new_constant 'RobotAt ?cnt))
      (assign ?cntn (inc_cnt ?cnt)))
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (CNT ?cnt))
     ((Instance RobotAt ?newrobotat)
      (HasRobot ?newrobotat trixi1)
      (HasArea ?newrobotat ?to)
      (CNT ?cntn)))
   ))
