# The ramp domain (DESIGN §2): a plank from the ground (at smaller x) up onto a target edge at
# x = reach.at.x, z = reach.height (a platform's front edge), resting at least min_overlap on
# it, its slope at most max_slope and within the friction angle, and neither end sliding.
smplan_domain: 1
name: ramp
doc: A plank ramp from the ground onto a platform.

goal_keys:
  reach: {kind: reach, required: true}       # {height, at: {x}}: the platform's front edge
  max_slope: {kind: number, default: 0.3}    # rad
  min_overlap: {kind: number, default: 0.15} # m of plank beyond the edge
  vehicle_mass: {kind: number, default: 20}  # kg, the test vehicle of the physics check

init: []

goal:
  - [ramped]

actions:
  - name: place_ramp
    params: {$l: plank}
    pre: [[free, $l]]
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
