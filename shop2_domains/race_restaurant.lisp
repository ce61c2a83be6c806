;;;; race_restaurant.lisp -- the RACE restaurant domain of Einig (2015), "Plan Evaluator (PlEv)",
;;;; reconstructed from Appendix A (Listings A.1-A.8) as stock SHOP2 / SHOP3 input.
;;;;
;;;; Non-standard Lisp functions called: NONE.  The domain uses only SHOP2's own constructs
;;;; (:operator, :method with if-then-else branches, :- axioms, not, imply, :immediate).
;;;;
;;;; RACE extensions replaced by standard SHOP2:
;;;;   * new_constant / inc_cnt / CNT (A.6-A.8): the thesis mints a fresh instance for every new
;;;;     RobotAt, On, Holding and posture fact and counts them with a global CNT fact.  Here the
;;;;     instances are fixed constants, so no operator touches a global counter:
;;;;       - one RobotAt instance per robot (ROBOTAT1); a base motion replaces its HasArea;
;;;;       - postures are constant instances named like their class (ARMTUCKEDPOSTURE is the
;;;;         one instance of class ArmTuckedPosture, TORSODOWNPOSTURE of TorsoDownPosture, ...);
;;;;       - (HasHoldingId ?gripper ?holding): the fixed Holding instance of a gripper;
;;;;       - (HasOnId ?trayArea ?on): the fixed On instance of a tray area (one object per area).
;;;;
;;;; Where this file differs from the printed listings, and why:
;;;;   * A.4: a drive after the driving posture may be FAST or SLOW (the plan sets of Appendix B:
;;;;     attend-table plan C and the door categories lower the torso and then drive SLOW), so the
;;;;     posture methods bind ?speed from (Instance Speed ?speed) instead of the literal `fast'.
;;;;     Whether FAST is allowed is checked by !move_base_param.
;;;;   * A.4 lines 33-37 / 83-87: "the tray is empty" tests every tray area (the printed test binds one
;;;;     empty area, which is true while another area holds an object).
;;;;   * A.2: (HasRobot ?robotat ?trixi1) is read as the constant trixi1, as everywhere else.
;;;;   * A.5-A.7: the torso test (Instance TorsoUpPosture ?torsoposture) is tied to the robot's torso
;;;;     with (HasTorsoPosture ?torso ?torsoposture); the arm posture is not re-minted.
;;;;   * A.8: !move_base_blind ?to ?origin (the listings print the premanipulation area first); the
;;;;     origin is bound to the robot's current area; a blind motion only leaves a manipulation area
;;;;     for its premanipulation area; !move_base_param checks the speed and the narrow door
;;;;     (chapter 3: "the parameterized movement operator also checks if there is an object on the
;;;;     tray"; chapter 3.2: a narrow door needs the arms tucked and the torso down).
;;;;   * Chapter 3: no tucking or carry posture inside a manipulation area ("the robot may not perform
;;;;     arm actions below the edge of the table").
;;;;   * Not printed in the thesis, written here: the posture operators (!move_torso, !tuck_arms,
;;;;     !move_arms_to_carryposture, !move_arm_to_side), torso_assume_driving_pose,
;;;;     arms_assume_driving_pose, assume_arms_tucked, prepare_arm_for_manipulation, the `different'
;;;;     axiom, and the top-level tasks of the pepper mill scenarios (chapter 7.3):
;;;;     arrive_with_free_hands / put_back_on_tray ("arrive with both hands free, same final state"),
;;;;     serve_object / hold_for_serving / pick_up_from_tray (Listings 7.1 and 7.2).
;;;;     The order of the steps inside them follows the parallel blocks of the listings, which print
;;;;     the steps of a block in plan order: [torso down, tuck] (B.19), [carry posture, torso down]
;;;;     and [arm to side, torso up] (B.56, 7.2).
;;;;
;;;; Problem files (problems/*.lisp) hold the world: rooms, counters 1-2 and tables 1-4 with their
;;;; (pre)manipulation areas, door1 (narrow) and door2 (wide) with a near-door area (PreDoorArea) in
;;;; each room, the speeds, the posture constants, the robot with torso, two arms (gripper and
;;;; Holding id each) and a tray with three areas (left, center, right; chapter 3: three objects on
;;;; the tray).  "Arms untucked" is ArmToSidePosture (plan B picks right after leaving the counter).
;;;;
;;;; Vocabulary (all symbols are read in upper case):
;;;;   (Instance ?class ?x)            class membership (Room, Door, Arm, LeftArm, RightArm, Torso,
;;;;                                   TrayArea, ManipulationArea, PreDoorArea, RobotAt, On,
;;;;                                   Holding, Speed, posture classes ...)
;;;;   (HasRobot ?robotat ?robot) (HasArea ?x ?area) (HasRoom ?area ?room)
;;;;   (HasPreManipulationArea ?manipulationArea ?preArea) (HasDoorProperty ?door narrow|wide)
;;;;   (HasGripper ?arm-or-holding ?gripper) (HasPassiveObject ?holding ?object)
;;;;   (HasPhysicalEntity ?on ?object) (HasArmPosture ?arm ?posture) (HasTorsoPosture ?torso ?posture)
;;;;   (hasAffordanceException ?objtype ?action)
;;;;   (SpeedRequiresDrivingPosture ?speed)   the speeds that need the driving posture (FAST)

(defdomain race_restaurant
  (

   ;; ------------------------------------------------------------------------------------------
   ;; Axioms
   ;; ------------------------------------------------------------------------------------------

   (:- (same ?x ?x) nil)
   (:- (different ?x ?y) ((not (same ?x ?y))))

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
      ;; the On instance of this tray area (in place of new_constant)
      (HasOnId ?trayArea ?newOn))
     ;; del
     ((Instance Holding ?holding)
      (HasGripper ?holding ?gripper)
      (HasPassiveObject ?holding ?object))
     ;; add
     ((Instance On ?newOn)
      (HasArea ?newOn ?trayArea)
      (HasPhysicalEntity ?newOn ?object)))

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
      ;; the Holding instance of this gripper (in place of new_constant)
      (HasHoldingId ?gripper ?newHolding))
     ;; del
     ((Instance On ?on)
      (HasArea ?on ?trayArea)
      (HasPhysicalEntity ?on ?object))
     ;; add
     ((Instance Holding ?newHolding)
      (HasGripper ?newHolding ?gripper)
      (HasPassiveObject ?newHolding ?object)))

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
      (Instance ArmDrivingPosture ?rightposture))
     ((HasArea ?robotat ?origin))
     ((HasArea ?robotat ?to)))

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
            (not (Instance TorsoDownPosture ?torsoposture)))))
     ((HasArea ?robotat ?origin))
     ((HasArea ?robotat ?to)))

   ;; Leave a manipulation area for its premanipulation area without obstacle detection.
   (:operator (!move_base_blind ?to ?origin)
     ((Instance RobotAt ?robotat)
      (HasRobot ?robotat trixi1)
      (HasArea ?robotat ?origin)
      (Instance ManipulationArea ?origin)
      (HasPreManipulationArea ?origin ?to))
     ((HasArea ?robotat ?origin))
     ((HasArea ?robotat ?to)))
   ))
