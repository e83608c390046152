# The ramp domain (DESIGN §2): a plank from the ground up onto a target edge where the wall
# plane through reach.at meets z = reach.height (the plane x = reach.at.x, climbing +x, unless
# reach.facing turns it), resting at least min_overlap on it, its slope at most max_slope and
# within the friction angle, and neither end sliding. The edge is a fixed
# object's front top edge (a platform); where there is none (a window sill in a wall), the
# plank is raised on a column of stacked boxes standing against the wall plane, its top within
# `tolerance` below the target height.
smplan_domain: 1
name: ramp
doc: A plank ramp from the ground onto a platform, or onto stacked boxes up to a sill.

goal_keys:
  reach: {kind: reach, required: true}       # {height, at: {x, y}, facing}: the target edge
  max_slope: {kind: number, default: 0.3}    # rad
  min_overlap: {kind: number, default: 0.15} # m of plank beyond the edge
  tolerance: {kind: number, default: 0.02}   # m: how far below the target a support may end
  vehicle_mass: {kind: number, default: 20}  # kg, the test vehicle of the physics check

init:
  - [idle]

goal:
  - [ramped]

actions:
  - name: place_ramp
    params: {$l: plank}
    pre: [[idle], [free, $l]]
    choose:
      $bottom: long_faces($l)
      $end: end_faces($l)            # the end on the ground
    place: {$l: free}
    add: [[ramped]]
    del: [[free, $l]]
    constraints:
      - ramp_plank:
          plank: $l
          bottom: [$l, $bottom]
          end: [$l, $end]
          reach: goal.reach
          max_slope: goal.max_slope
          min_overlap: goal.min_overlap
          friction: world.friction
          vehicle_mass: goal.vehicle_mass

  - name: place_raised_ramp
    params: {$l: plank}
    pre: [[support, $s], [free, $l]]
    choose:
      $bottom: long_faces($l)
      $end: end_faces($l)
    place: {$l: free}
    add: [[ramped]]
    del: [[free, $l]]
    constraints:
      - raised_ramp:
          plank: $l
          bottom: [$l, $bottom]
          end: [$l, $end]
          support: $s
          reach: goal.reach
          max_slope: goal.max_slope
          min_overlap: goal.min_overlap
          friction: world.friction
          tolerance: goal.tolerance
          vehicle_mass: goal.vehicle_mass

  - name: stack_support
    params: {$b: box}
    pre: [[support, $s], [free, $b]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on: $s, base: $base, turn: $turn}}
    add: [[support, $b]]
    del: [[support, $s], [free, $b]]
    constraints:
      - support_height: {top: $b, reach: goal.reach, tolerance: goal.tolerance}
      - stair_column: {object: $b, reach: goal.reach}
      - stack_stable: {object: $b}

  - name: start_support
    params: {$b: box}
    pre: [[idle], [free, $b]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on_ground: $base, turn: $turn}}
    add: [[support, $b]]
    del: [[idle], [free, $b]]
    constraints:
      - support_height: {top: $b, reach: goal.reach, tolerance: goal.tolerance}
      - stair_column: {object: $b, reach: goal.reach}
      - stack_stable: {object: $b}
