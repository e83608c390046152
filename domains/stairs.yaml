# The stairs domain (DESIGN §2; seed 002 §2.1, the two-step stairs to a window): boxes on the
# ground or stacked, in columns; each column's top is a step. The climb runs along +x (or along
# reach.facing) from the ground up to the wall plane through reach.at; columns are built wall
# first, each bottom-up.
#
# Every box rests on a chosen base face with a quarter turn, so heights are constants of the
# choices and every constraint is linear in the boxes' (u, v): nodes are solved as linear
# programs (an exact answer, or a proof that none exists).
smplan_domain: 1
name: stairs
doc: Stairs of boxes from the ground up to a window sill.

goal_keys:
  reach: {kind: reach, required: true}       # {height, at: {x, y}, facing}: the sill, the wall
  max_rise: {kind: number, required: true}   # m, between successive step tops
  min_tread: {kind: number, default: 0.25}   # m, exposed depth of each tread along the climb
  min_width: {kind: number, default: 0.3}    # m, the lane across every tread
  tolerance: {kind: number, default: 0.02}   # m, gap allowed from a tread to its riser / wall
  vehicle_mass: {kind: number, default: 20}  # kg, the test vehicle of the physics check

init:
  - [idle]

goal:
  - [climbable]

actions:
  # Tried in this order at each node: finish the stairs, close the open column as a step,
  # stack on it, start a new column.
  - name: finish
    pre: [[idle], [stepped]]
    add: [[climbable]]
    constraints:
      - stair_foot: {max_rise: goal.max_rise}

  - name: step
    pre: [[open, $s]]
    add: [[idle], [stepped]]
    del: [[open, $s]]
    constraints:
      - stair_step:
          top: $s
          reach: goal.reach
          max_rise: goal.max_rise
          min_tread: goal.min_tread
          min_width: goal.min_width
          tolerance: goal.tolerance
          vehicle_mass: goal.vehicle_mass

  - name: stack
    params: {$b: box}
    pre: [[open, $s], [free, $b]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on: $s, base: $base, turn: $turn}}
    add: [[open, $b]]
    del: [[open, $s], [free, $b]]
    constraints:
      - column_reach: {top: $b, reach: goal.reach, max_rise: goal.max_rise}
      - stair_column: {object: $b, reach: goal.reach}
      - stack_stable: {object: $b}

  - name: start_column
    params: {$b: box}
    pre: [[idle], [free, $b]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on_ground: $base, turn: $turn}}
    add: [[open, $b]]
    del: [[idle], [free, $b]]
    constraints:
      - column_reach: {top: $b, reach: goal.reach, max_rise: goal.max_rise}
      - stair_column: {object: $b, reach: goal.reach}
      - stack_stable: {object: $b}
