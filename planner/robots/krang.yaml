# Golem Krang (DESIGN §6; seed 002 §2.2, §3): two-wheeled balancing base, waist, torso yaw and
# two 7-DOF Schunk arms; 1.9 m tall, about 145 kg.
smplan_robot: 1
name: krang
description: Golem Krang, two-wheeled humanoid pushing with waist and wheels, arms braked
mass: 145
# The seed's experiments limit the force Krang applies to the environment to 300 N.
max_hand_force: 300
# Hand heights at which Krang can push straight down with its arms braked and its waist and
# wheels doing the work. From the chain lengths: shoulders sit about 1.55 m above the ground
# upright (wheel radius 0.264 + 0.5074 + 0.1098 + 0.6694); a braked arm reaches down and forward
# about 0.6-1.1 m of its 1.29 m length, and the waist (0-2.7 rad) lowers the shoulders further.
# The band is deliberately narrower than that geometry allows, since a push needs the forearm
# roughly vertical; the kinematics backend (a later issue) replaces it with real IK.
reach_band: {min_height: 0.45, max_height: 1.25}
