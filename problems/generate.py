"""Write the problem files from one description of the restaurant.

Every scenario shares the restaurant of the thesis's fig. 3.1 (``restaurant.facts``: rooms, furniture,
areas, doors, the robot's parts); a scenario adds where the robot stands, what is on its tray, and its
top-level tasks.  Each generated ``.lisp`` file is a complete SHOP2 problem (valid input for a stock
SHOP2/SHOP3), so the world is written into every file — but it is written from here, and
``tests/test_problems.py`` fails when a committed file differs from what this script writes.

    python problems/generate.py          # rewrite the files
    python problems/generate.py --check  # exit 1 if any file is out of date
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = "Domain: shop2_domains/race_restaurant.lisp.  Initial state from chapters 3 and 7.3 of"
EMPTY_TRAY = ("   ;; --- the tray is empty ---------------------------------------------------------------",)
MILL_ON_TRAY = (
    "   ;; --- the pepper mill stands on the right tray area ------------------------------------",
    "   (Instance PepperMill pepperMill)",
    "   (Instance On onTrayAreaRight1)",
    "   (HasArea onTrayAreaRight1 trayAreaRight1)",
    "   (HasPhysicalEntity onTrayAreaRight1 pepperMill)",
)


@dataclass(frozen=True)
class Scenario:
    name: str
    header: tuple[str, ...]     # what the scenario is (comment lines after the file name)
    counter: int                # the robot starts at this counter's manipulation area
    tray: tuple[str, ...]
    tasks: tuple[str, ...]


def _attend(n: int) -> Scenario:
    return Scenario(f"attend_table{n}",
                    (f"attend table {n} (chapter 3.1, Appendix B.{n}): drive from counter 1 to table {n}.",),
                    1, EMPTY_TRAY, (f"(drive_to preManipulationAreaSouthTable{n})",))


def _pepper(n: int) -> Scenario:
    return Scenario(f"pepper_mill{n}",
                    (f"pepper mill (chapter 7.3, Appendix B.6): arrive at table {n} with both hands free,",
                     "the pepper mill back on the tray."),
                    1, MILL_ON_TRAY, (f"(arrive_with_free_hands preManipulationAreaSouthTable{n})",))


SCENARIOS = (
    *(_attend(n) for n in range(1, 5)),
    Scenario("door", ("door (chapter 3.2, Appendix B.5): from counter 2 in the hallway through a door to table 4.",),
             2, EMPTY_TRAY, ("(drive_to preManipulationAreaSouthTable4)",)),
    *(_pepper(n) for n in range(1, 5)),
    Scenario("serve_pepper_mill4",
             ("serve the pepper mill to table 4 (chapter 7.3, Listings 7.1 and 7.2): arrive",
              "holding the mill, the arm at the side and the torso up."),
             1, MILL_ON_TRAY, ("(serve_object pepperMill preManipulationAreaSouthTable4)",)),
    Scenario("tour_tables",
             ("a tour (not in the thesis; the branch-and-bound scenario, bench/bench_bnb.py):",
              "from counter 2 in the hallway through a door to table 4, then on to tables 1, 3 and 2 and back to",
              "counter 1.  Every leg can be driven in several ways, so the plan counts multiply: the door's 54",
              "decompositions times 3 per further leg (4374).  State as in door.lisp.  The table-to-table drives have",
              "no thesis durations: use --estimate-unknown (sim/world.json) to estimate them from their lengths."),
             2, EMPTY_TRAY, ("(drive_to preManipulationAreaSouthTable4)", "(drive_to preManipulationAreaSouthTable1)",
                             "(drive_to preManipulationAreaSouthTable3)", "(drive_to preManipulationAreaSouthTable2)",
                             "(drive_to preManipulationAreaEastCounter1)")),
)


def render(s: Scenario, world: str) -> str:
    head = [f";;;; {s.name}.lisp -- {s.header[0]}"] + [f";;;; {line}" for line in s.header[1:]]
    head += [f";;;; {SOURCE}", ";;;; Einig (2015): robot trixi1 in front of a counter, torso up, both arms untucked."]
    robot = [
        f"   ;; --- initial state: at counter {s.counter}'s manipulation area, torso up, arms untucked ----",
        "   (Instance RobotAt robotAt1)",
        "   (HasRobot robotAt1 trixi1)",
        f"   (HasArea robotAt1 manipulationAreaEastCounter{s.counter})",
        "   (HasTorsoPosture torso1 TorsoUpPosture)",
        "   (HasArmPosture rightArm1 ArmToSidePosture)",
        "   (HasArmPosture leftArm1 ArmToSidePosture)",
    ]
    tasks = [f"  ({s.tasks[0]}" + ("))" if len(s.tasks) == 1 else "")]
    for k, t in enumerate(s.tasks[1:], 1):
        tasks.append(f"   {t}" + ("))" if k == len(s.tasks) - 1 else ""))
    lines = [*head, "", f"(defproblem {s.name} race_restaurant", "  (", *robot, *s.tray,
             world.rstrip("\n"), "   )", *tasks]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    world = (HERE / "restaurant.facts").read_text()
    stale = []
    for s in SCENARIOS:
        path = HERE / f"{s.name}.lisp"
        text = render(s, world)
        if path.exists() and path.read_text() == text:
            continue
        stale.append(path.name)
        if "--check" not in argv:
            path.write_text(text)
    if "--check" in argv and stale:
        print("out of date: " + ", ".join(stale) + " (run python problems/generate.py)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
