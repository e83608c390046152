# The bridge domain (DESIGN §2): a plank resting on two ledges (fixed objects), optionally
# raised on boxes stacked on either ledge, with at least min_overlap on each. A level plank
# (both supports equally high) lies flat: every constraint is then linear (the LP path). A
# sloped one rests on the supports' facing top edges (LM).
smplan_domain: 1
name: bridge
doc: A plank bridge over a gap between two ledges.

goal_keys:
  span: {kind: span, required: true}          # {from: NAME, to: NAME}: the two ledges
  max_slope: {kind: number, default: 0.25}    # rad
  min_overlap: {kind: number, default: 0.1}   # m on each support
  vehicle_mass: {kind: number, default: 20}   # kg, the test vehicle of the physics check

constants:
  near: goal.span.from
  far: goal.span.to

init:
  - [surface, near, near]     # what the plank would rest on at each end: the ledge itself
  - [surface, far, far]

goal:
  - [crossed]

actions:
  - name: place_level_bridge
    params: {$l: plank}
    pre: [[free, $l], [surface, near, $a], [surface, far, $c]]
    choose:
      $bottom: long_faces($l)
      $turn: turns($l, $bottom)
    place: {$l: {on: $a, base: $bottom, turn: $turn}}
    add: [[crossed]]
    del: [[free, $l]]
    constraints:
      - plank_length: {plank: $l, from: $a, to: $c, min_overlap: goal.min_overlap}
      - level_bridge: {plank: $l, from: $a, to: $c, min_overlap: goal.min_overlap}

  - name: place_sloped_bridge
    params: {$l: plank}
    pre: [[free, $l], [surface, near, $a], [surface, far, $c]]
    choose:
      $bottom: long_faces($l)
      $end: end_faces($l)           # the end that rests on the lower support
    place: {$l: free}
    add: [[crossed]]
    del: [[free, $l]]
    constraints:
      - plank_length: {plank: $l, from: $a, to: $c, min_overlap: goal.min_overlap}
      - sloped_bridge:
          plank: $l
          bottom: [$l, $bottom]
          end: [$l, $end]
          from: $a
          to: $c
          max_slope: goal.max_slope
          min_overlap: goal.min_overlap
          friction: world.friction
          vehicle_mass: goal.vehicle_mass

  - name: raise_near
    params: {$b: box}
    pre: [[free, $b], [surface, near, $s]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on: $s, base: $base, turn: $turn}}
    add: [[surface, near, $b]]
    del: [[free, $b], [surface, near, $s]]
    constraints:
      - stack_stable: {object: $b}

  - name: raise_far
    params: {$b: box}
    pre: [[free, $b], [surface, far, $s]]
    choose:
      $base: bases($b)
      $turn: turns($b, $base)
    place: {$b: {on: $s, base: $base, turn: $turn}}
    add: [[surface, far, $b]]
    del: [[free, $b], [surface, far, $s]]
    constraints:
      - stack_stable: {object: $b}
