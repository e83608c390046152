# The lever domain (DESIGN §2, seed 002 §2.1 and §3): a fulcrum on the ground on one of its
# faces, a lever across the fulcrum's top edge with its tip at the load's lift point, and the
# robot pushing down on the lever's free end until the load tips over.
smplan_domain: 1
name: lever
doc: Overturn a load too heavy to push with a lever on a fulcrum.

goal_keys:
  overturn: {kind: object, required: true}
  max_hand_force: {kind: number, default: robot.max_hand_force}

constants:
  load: goal.overturn

# One fulcrum and one lever per design: each placing action consumes its "need".
init:
  - [need_fulcrum]
  - [need_lever]

goal:
  - [overturned, load]

actions:
  - name: place_fulcrum
    params: {$f: block}
    pre: [[need_fulcrum], [free, $f]]
    choose:
      $base: faces($f)
    place: {$f: {on_ground: $base}}
    add: [[fulcrum, $f, $base]]
    del: [[need_fulcrum], [free, $f]]
    constraints:
      - com_over_face: {face: [$f, $base]}
      # The fulcrum stays on the robot's side of the load.
      - min_distance: {a: $f, plane: lift_face(load), min: 0.0}

  - name: place_lever
    params: {$l: plank}
    pre: [[need_lever], [free, $l], [fulcrum, $f, $base]]
    choose:
      $edge: top_edges($f, $base)
      $tip: end_faces($l)
      $bottom: long_faces($l)
    # The plank across the fulcrum's edge, square to the lift face, its top face through the
    # lift point: the contacts below then hold by construction (``Model.place_across``).
    place:
      $l: {across: [$f, $edge], bottom: $bottom, tip: $tip, at: lift_point(load),
           facing: lift_face(load)}
    add: [[lever, $l, $bottom, $tip, $f, $edge]]
    del: [[need_lever], [free, $l]]
    constraints:
      - edge_on_face: {edge: [$f, $edge], face: [$l, $bottom]}
      - point_on_face:
          point: lift_point(load)
          face: opposite($l, $bottom)
      - square_to_face: {object: $l, face: lift_face(load)}
      # The tip under the lift point, inside the load's slot if it has one (else outside the
      # load); the lever does not enter the fulcrum, nor the ground.
      - in_slot:
          lever: $l
          tip: [$l, $tip]
          top: opposite($l, $bottom)
          lift: lift_point(load)
          plane: lift_face(load)
      - min_distance: {a: $f, plane: [$l, $bottom], min: 0.0}
      - above_ground: {object: $l}
      # The lever can finish the stroke: at the load's tip-over it still bears on the load,
      # and nothing of it is in the ground.
      - lever_stroke:
          lever_face: [$l, $bottom]
          tip: [$l, $tip]
          edge: [$f, $edge]
          load: load
          lift: lift_point(load)

  - name: push
    pre: [[lever, $l, $bottom, $tip, $f, $edge]]
    add: [[overturned, load]]
    constraints:
      - lever_moment:
          lever_face: [$l, $bottom]
          tip: [$l, $tip]
          edge: [$f, $edge]
          load: load
          lift: lift_point(load)
          max_force: goal.max_hand_force
          friction: world.friction
      # The same through the stroke, at a subset of the steps the re-check computes.
      - stroke_statics:
          lever_face: [$l, $bottom]
          tip: [$l, $tip]
          edge: [$f, $edge]
          load: load
          lift: lift_point(load)
          max_force: goal.max_hand_force
          friction: world.friction
      # Search devices (not written into the plan): the hand within the heights the robot
      # can reach, balanced, with no push (the stroke's end, the lift-off).
      - hand_in_reach: {lever: $l}
      - reachable: {lever: $l}
      # Where the robot's part of the stroke ends and where the push jumps (a search device:
      # the re-check follows the whole stroke with the robot).
      - reachable_along_stroke: {lever: $l}
