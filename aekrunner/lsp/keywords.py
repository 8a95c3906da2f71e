"""What each keyword of the language means, in the words of the reference (docs/language.md).

Why a copy: the reference is not part of the installed package, and a hover must not depend on a
checkout. Each text is copied from the section of the reference named with it (paragraphs, list
items or table rows, as written there); tests/lsp/test_hover.py keeps the copies verbatim and
checks that every method, end condition, block field, declaration, unit and profile key of the
grammar has an entry.
"""

from __future__ import annotations

from typing import NamedTuple


class Entry(NamedTuple):
    """A keyword's kind (as a hover names it), the reference's headings it is copied from, and
    the markdown copied."""

    kind: str
    headings: tuple[str, ...]
    text: str


METHOD = "method"
END_CONDITION = "end condition"
BLOCK_FIELD = "block field"
DECLARATION = "declaration"
DECISION_CASE = "decision case"
BRANCH_TARGET = "branch target"
UNIT = "unit"
PROFILE_KEY = "profile key"
VALUE = "value"

KEYWORDS: dict[str, Entry] = {
    "trace": Entry(METHOD, ("5.2 trace left / trace right",), (
        "PD (or PID) line trace along one edge of the line, at a fixed speed, steering so that the "
        "light reading stays at `target`. `left` and `right` name the edge of the line that is "
        "followed. Needs `speed`, `pd` or `pid`, and `target` (or a calibrated midpoint).")),
    "navigate": Entry(METHOD, ("5.3 navigate to",), (
        "`navigate to POINT` drives towards a point of the field, steering on the bearing error with "
        "the PD gains, at a fixed speed. The point is `(x, y)` or a point constant. Needs `speed` and "
        "`pd`/`pid`. A navigate block does not stop by itself at the point: give an `area` end "
        "condition around it.")),
    "turn": Entry(METHOD, ("5.4 turn to", "5.5 turn by"), (
        "`turn to ANGLE` spins in place to an absolute heading, taking the short way round. `speed` "
        "caps the turn rate.\n"
        "\n"
        "`turn by ANGLE` spins in place by a relative angle, from the heading at the block start. "
        "Positive turns left (counter-clockwise), negative turns right.")),
    "straight": Entry(METHOD, ("5.6 straight",), (
        "`straight` drives straight ahead, holding the heading the block started with. Needs `speed`; "
        "`pd` or `pid` are optional steering gains.")),
    "stop": Entry(METHOD, ("5.7 stop",), (
        "`stop` stands still (a balancing robot keeps balancing). It takes no speed; only `pwm_offset`, "
        "`correct` and `until`.")),
    "scan": Entry(METHOD, ("5.8 scan left / scan right",), (
        "`scan left` or `scan right` spins in place in that direction while the ultrasonic sensor looks "
        "for partitions. `range` is how far a detection may be (longer echoes are ignored); each "
        "`detect` names an observation, true when a partition was seen between two angles from the "
        "heading at the scan start. Use the results in a [decision](#9-decisions). Needs `speed`.")),
    "area": Entry(END_CONDITION, ("7.1 area",), (
        "`area AREA`: the estimated position (X, Y) is inside a rectangle or a circle (or an area "
        "constant).")),
    "distance": Entry(END_CONDITION, ("7.2 distance",), (
        "`distance LENGTH`: the robot has travelled this far (forwards or backwards). Must be greater "
        "than 0.")),
    "time": Entry(END_CONDITION, ("7.3 time",), (
        "`time DURATION`: this much time has passed. Must be greater than 0.")),
    "color": Entry(END_CONDITION, ("7.4 color",), (
        "`color white|black|gray|red|yellow|green|blue`: the light sensor classifies its reading as "
        "that colour. `for N` asks for N samples in a row (a whole number of at least 1) against "
        "noise. Telling `gray` apart needs `light { gray ... }`; red, yellow, green and blue need a "
        "colour sensor and are told by their hue (see [light](#45-light)). With a branch on each, one "
        "block decides by colour:")),
    "step": Entry(END_CONDITION, ("7.5 step",), (
        "`step`: a step was hit. It holds when the standard deviation of the gyro over a short window "
        "rises above a threshold. `above N` gives the threshold (a plain number greater than 0, in gyro "
        "units) and `over DURATION` the window (8 ms to 5 s). Both are optional (when left out, `above "
        "10` and `over 100 ms` are used), and may be given in either order; the formatter writes "
        "`above` first.")),
    "turned": Entry(END_CONDITION, ("7.6 turned",), (
        "`turned ANGLE`: the heading has changed by this much, either way. Must be greater than 0 "
        "(write `turned 90 deg` for a right turn too).")),
    "sonar": Entry(END_CONDITION, ("7.7 sonar below",), (
        "`sonar below LENGTH`: the ultrasonic sensor reads closer than this. Must be greater than 0.")),
    "pitch": Entry(END_CONDITION, ("7.8 pitch above",), (
        "`pitch above ANGLE`: the body leans forward or back by more than this angle (more than 0, at "
        "most 90 deg). `for DURATION` asks for the lean to last that long (0 to 10 s) before the "
        "condition holds, so that one jolt does not end the block. The lean is what the gyro shows: its "
        "rate integrated with a leak of one second, so that a slow drift of the gyro does not build up. "
        "It sees a seesaw tipping or the robot leaning against a step; a body that stays tilted for "
        "much longer than a second, on a slope, reads as upright again.")),
    "speed": Entry(BLOCK_FIELD, ("6.1 speed",), (
        "`speed N`: the forward speed command, a plain number from −100 to 100. For `turn` and `scan` "
        "blocks it is the turn rate.\n"
        "\n"
        "`speed N to M over D` is a **ramp**: the block starts at speed `N` and its speed changes "
        "linearly to `M` over `D`, then stays at `M`.")),
    "pd": Entry(BLOCK_FIELD, ("6.2 pd",), (
        "`pd P D`: the proportional and derivative gains of the steering controller, plain numbers, 0 "
        "or more.")),
    "pid": Entry(BLOCK_FIELD, ("6.3 pid",), (
        "`pid P I D`: the same with an integral gain. Note the order: P, then I, then D. A block has "
        "either `pd` or `pid`, not both (E211).")),
    "target": Entry(BLOCK_FIELD, ("6.4 target",), (
        "`target` is the light value that a `trace` block steers to. Two forms:\n"
        "\n"
        "- a raw sensor reading, a plain number of 0 or more: `target 600`;\n"
        "- a percentage of the way from the calibrated white (0 %) to the calibrated black (100 %): "
        "`target 50 %`. It must be from 0 % to 100 %. It relies on `light` giving `white` and `black`.")),
    "pwm_offset": Entry(BLOCK_FIELD, ("6.5 pwm_offset",), (
        "`pwm_offset N`: a value from −100 to 100 added to both motor PWMs after the balance "
        "controller. A positive value makes the body lean back, as on the stairs.")),
    "tolerance": Entry(BLOCK_FIELD, ("6.6 tolerance",), (
        "`tolerance ANGLE` (for `turn` only): how close to the goal heading counts as reached, which "
        "ends the block. It must be greater than 0 and at most 180 deg. Without it, 2 deg is used.")),
    "range": Entry(BLOCK_FIELD, ("6.7 range",), (
        "`range LENGTH` (for `scan` only): the sonar range of the scan. Echoes farther than this are "
        "ignored. It must be greater than 0 and at most 2550 mm (255 cm). Without it, 450 mm is used: "
        "short enough that other objects are not taken for partitions.")),
    "detect": Entry(BLOCK_FIELD, ("6.8 detect",), (
        "`detect NAME from ANGLE to ANGLE` (for `scan` only, repeatable): names an observation that is "
        "true when a partition is seen between the two angles. The angles are measured from the heading "
        "at the scan start, **in the direction of the scan**: for `scan left` counter-clockwise, for "
        "`scan right` clockwise. So `from 0 deg to 60 deg` is the first 60 degrees of the spin either "
        "way. The first angle must be the smaller one; both must be from −360 to 360 deg.")),
    "correct": Entry(BLOCK_FIELD, ("6.9 correct",), (
        "`correct NAME, NAME, ...` arms correction points (declared with "
        "[`correction`](#46-correction)) while the block runs. Each fires once, when the estimated "
        "position enters its area during the block (see "
        "[runtime.md](runtime.md#6-coordinate-corrections)).")),
    "until": Entry(BLOCK_FIELD, ("6.10 until",), (
        "`until` gives the block's end conditions: the block ends as soon as one of them holds. One "
        "condition may follow `until` directly; several go between braces, one after the other. A block "
        "has one `until` (a second one is E211: put all conditions in one `until { ... }`). An empty "
        "`until { }` counts as no end condition (E502, except for `turn`).")),
    "strategy": Entry(DECLARATION, ("4.1 strategy",), (
        "`strategy \"NAME\"` names the strategy. It must come first; only comments and blank lines may "
        "come before it. The name is free text.")),
    "course": Entry(DECLARATION, ("4.2 course",), (
        "`course MAP SIDE` says which field map and which course the strategy runs on. `MAP` is the "
        "name of a built-in map (an identifier, such as `etrobo2010`) or a quoted path to a map file "
        "(`course \"maps/practice.toml\" out`), taken from the strategy's folder. `SIDE` is `in` or "
        "`out` (the 2010 courses), or `l` or `r`: today's pair of courses, each the mirror image of "
        "the other across the sheet's vertical centre line.")),
    "const": Entry(DECLARATION, ("4.3 const",), (
        "`const NAME = VALUE` names a value: a plain number, a quantity with its unit, a point or an "
        "area. A constant may use other constants, in any order, but not itself (E212). Where it is "
        "used, it must be of the right kind and dimension: a length constant cannot be a `speed` "
        "(E301), a number constant cannot be a point (E302).")),
    "profile": Entry(DECLARATION, ("4.4 profile",), (
        "`profile NAME { KEY VALUE ... }` holds the parameters of one robot. A strategy may declare "
        "several profiles, one per robot. `extends OTHER` starts from another profile's fields and "
        "overrides some of them; the chain may be longer, but not circular (E210). Every key is "
        "optional, and each may be given once per profile (E211).")),
    "extends": Entry(DECLARATION, ("4.4 profile",), (
        "`extends OTHER` starts from another profile's fields and overrides some of them; the chain may "
        "be longer, but not circular (E210).")),
    "light": Entry(DECLARATION, ("4.5 light",), (
        "`light { ... }` is the light-sensor calibration measured on site. A strategy has at most one "
        "(E208).")),
    "correction": Entry(DECLARATION, ("4.6 correction",), (
        "`correction NAME { ... }` declares a coordinate correction point: where the robot's estimated "
        "heading, X or Y is reset to a known value.\n"
        "\n"
        "- `heading ANGLE`, `x LENGTH`, `y LENGTH` set a value. At least one of them is required (E504).\n"
        "- `heading by ANGLE`, `x by LENGTH`, `y by LENGTH` nudge the value instead: the amount is "
        "added to the current estimate (`x by 5 mm` after the slope).\n"
        "- `within AREA` is the place where the correction applies: a `rect` or a `circle`, or an area "
        "constant. It is required (E504).")),
    "within": Entry(DECLARATION, ("4.6 correction",), (
        "- `within AREA` is the place where the correction applies: a `rect` or a `circle`, or an area "
        "constant. It is required (E504).")),
    "defaults": Entry(DECLARATION, ("4.7 defaults",), (
        "`defaults { FIELDS }` gives block fields to the blocks that follow, so they need not repeat "
        "them. It takes only `speed`, `pd`/`pid`, `target`, `pwm_offset`, `tolerance`, `range` and "
        "`until`; other fields are E503. The values are checked where the `defaults` is written. An "
        "`until` in `defaults` is a shared guard, with rules of its own: see [Shared "
        "guards](#shared-guards) below.")),
    "section": Entry(DECLARATION, ("4.8 section",), (
        "`section NAME { ITEMS }` is a part of the course, for example the seesaw. Its items are "
        "blocks, decisions, `defaults`, `finish`, `abort` and `next`. Section names are identifiers and "
        "must be unique (E202).")),
    "library": Entry(DECLARATION, ("4.9 library and import",), (
        "A team's IN and OUT strategies share their robot, its light calibration and most of their "
        "speeds. Write those once, in a **library**: a file that begins with `library \"NAME\"` in place "
        "of `strategy`, and holds definitions only: `const`, `profile`, `light`, `correction` and its "
        "own `import` lines (a `section` or a `defaults` in a library is E706). A library has no "
        "`course` line and nothing to run: `aek run`, `sweep`, `view` and `graph` refuse it, while `aek "
        "check`, `lint` and `fmt` take it as they take a strategy.")),
    "import": Entry(DECLARATION, ("4.9 library and import",), (
        "`import \"PATH\"` takes in every definition of that library, as if it were written where the "
        "`import` line is. It may stand wherever a declaration may, and the file may have several.")),
    "map": Entry(VALUE, ("4.10 the map's names",), (
        "`map.NAME` is a place of the map that the `course` line names, usable wherever a value of its "
        "kind goes: in a `const`, as a navigation target, inside a `circle`, as an area. The names are "
        "those of the strategy's course (`in` or `out`); a name that is not an identifier is quoted "
        "(`map.\"before the seesaw\"`).")),
    "block": Entry(DECLARATION, ("5.1 block",), (
        "`block \"NAME\" METHOD { FIELDS }` is one step of the run. The name is quoted, is often "
        "Japanese, and must be unique within its section (E203); the same name may appear in different "
        "sections. The method says how the robot drives. The fields give its parameters and its end "
        "conditions. Every block needs an end condition (`until`, E502), except a `turn` block, which "
        "ends by itself when it reaches its heading.")),
    "decide": Entry(DECLARATION, ("9. Decisions",), (
        "`decide \"NAME\" { CASES }` chooses where to go from the observations of scan blocks (see "
        "[detect](#68-detect)). It is an item of a section, reached like a block, and it can be a "
        "branch target by its quoted name. Its name shares the section's block names (E203).\n"
        "\n"
        "- `when CONDITION -> target`: the cases are tried in order; the first whose condition holds is "
        "taken. At least one `when` is required (E505).\n"
        "- `otherwise -> target`: optional, last; taken when no case holds. Without `otherwise`, when "
        "no case holds the run goes on with the next item of the section.")),
    "when": Entry(DECISION_CASE, ("9. Decisions",), (
        "- `when CONDITION -> target`: the cases are tried in order; the first whose condition holds is "
        "taken. At least one `when` is required (E505).")),
    "otherwise": Entry(DECISION_CASE, ("9. Decisions",), (
        "- `otherwise -> target`: optional, last; taken when no case holds. Without `otherwise`, when "
        "no case holds the run goes on with the next item of the section.")),
    "finish": Entry(BRANCH_TARGET, ("8.5 finish", "10. finish, abort and next statements"), (
        "`-> finish` ends the run successfully.\n"
        "\n"
        "`finish`, `abort` and `next` may also stand alone as items of a section. When the run reaches "
        "one (by running off the block before it), `finish` ends it successfully, `abort` ends it as a "
        "failure, with an optional quoted reason, and `next` goes on to the next section in file order "
        "(an error, E204, in the last section).")),
    "abort": Entry(BRANCH_TARGET, ("8.6 abort", "10. finish, abort and next statements"), (
        "`-> abort` or `-> abort \"reason\"` ends the run as a failure. The reason is free text.\n"
        "\n"
        "`finish`, `abort` and `next` may also stand alone as items of a section. When the run reaches "
        "one (by running off the block before it), `finish` ends it successfully, `abort` ends it as a "
        "failure, with an optional quoted reason, and `next` goes on to the next section in file order "
        "(an error, E204, in the last section).")),
    "next": Entry(BRANCH_TARGET, ("8.7 next", "10. finish, abort and next statements"), (
        "`-> next` goes on to the start of the next section in file order: where running off the end of "
        "the section would go, but written, so that a reader (and lint rule [L020](rules/L020.md)) "
        "knows it is meant. It is most useful when the next section is also a branch target.\n"
        "\n"
        "`finish`, `abort` and `next` may also stand alone as items of a section. When the run reaches "
        "one (by running off the block before it), `finish` ends it successfully, `abort` ends it as a "
        "failure, with an optional quoted reason, and `next` goes on to the next section in file order "
        "(an error, E204, in the last section).")),
    "mm": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `mm` | length | 1 mm |")),
    "cm": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `cm` | length | 10 mm |")),
    "m": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `m` | length | 1000 mm |")),
    "deg": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `deg` | angle | 1 degree |")),
    "rad": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `rad` | angle | 180/π degrees |")),
    "ms": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `ms` | time | 1 ms |")),
    "s": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `s` | time | 1000 ms |")),
    "%": Entry(UNIT, ("Units",), (
        "| unit | dimension | in canonical units |\n"
        "|---|---|---|\n"
        "| `%` | fraction | 0.01 |")),
    "wheel_radius": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `wheel_radius` | length, 1 mm to 1000 mm | wheel radius, used by the odometry |")),
    "half_tread": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `half_tread` | length, 1 mm to 1000 mm | half the distance between the two wheels |")),
    "gains": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `gains` | `nxt` or `rcx` | the balance controller's gain preset (default `rcx`, the one made "
        "for the default 40 mm wheel): made for wheels of 29.6..34.6 mm radius (`nxt`, nxtOSEK's NXT "
        "standard tyre gains), or of 38.2..45.7 mm (`rcx`, the RCX motorcycle tyre, 81.6 mm across) |")),
    "drive": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `drive` | `balance` or `direct` | motors driven through the balance controller (a balancing "
        "robot), or directly (a robot that does not balance) |")),
    "k_f": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `k_f` | 4 plain numbers | the balance controller's state-feedback gains |")),
    "k_i": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `k_i` | plain number | the balance controller's integral gain |")),
    "k_thetadot": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `k_thetadot` | plain number | scale from the forward command to the target wheel speed |")),
    "k_phidot": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `k_phidot` | plain number | scale of the turn command |")),
    "a_d": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `a_d` | plain number, between 0 and 1 (exclusive) | low-pass factor of the wheel speed |")),
    "a_r": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `a_r` | plain number, between 0 and 1 (exclusive) | low-pass factor of the forward command |")),
    "gyro_offset": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `gyro_offset` | plain number | the gyro reading at rest |")),
    "heading": Entry(PROFILE_KEY, ("4.4 profile", "4.6 correction"), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `heading` | `odometry` or `imu` | where the estimated heading's changes come from: the two "
        "wheels' encoders (default), or the gyro's yaw rate integrated (a SPIKE hub's IMU). With `imu` "
        "the distance still comes from the wheels |\n"
        "\n"
        "- `heading ANGLE`, `x LENGTH`, `y LENGTH` set a value. At least one of them is required "
        "(E504).")),
    "battery": Entry(PROFILE_KEY, ("4.4 profile",), (
        "| key | value | meaning |\n"
        "|---|---|---|\n"
        "| `battery` | plain number, > 0 | battery voltage in mV |")),
    "rect": Entry(VALUE, ("Points and areas",), (
        "| value | form | example |\n"
        "|---|---|---|\n"
        "| rectangle | `rect POINT .. POINT`, two opposite corners in any order | `rect (4750 mm, 300 "
        "mm) .. (5150 mm, 700 mm)` |\n"
        "| turned rectangle | `rect POINT .. POINT rotated ANGLE`: the rectangle turned about its "
        "centre, counter-clockwise | `rect (1400 mm, 3300 mm) .. (1500 mm, 3500 mm) rotated 30 deg` |")),
    "circle": Entry(VALUE, ("Points and areas",), (
        "| value | form | example |\n"
        "|---|---|---|\n"
        "| circle | `circle POINT r LENGTH` | `circle (5239 mm, 2900 mm) r 80 mm` |")),
    "along": Entry(VALUE, ("Points and areas",), (
        "| value | form | example |\n"
        "|---|---|---|\n"
        "| stretch of the line | `along FROM .. TO`, or `along FROM .. TO wide LENGTH`: the course's "
        "line from `FROM` to `TO`, `wide` across it (200 mm unless given) | `along 2.4 m .. 2.6 m`, "
        "`along map.O .. 2.6 m wide 100 mm` |")),
}
