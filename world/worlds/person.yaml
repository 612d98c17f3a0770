# SPDX-License-Identifier: Apache-2.0
# Dynamic braking test (paper, Results, "Braking in front of a dynamic obstacle"): a person
# steps into the drone's path when it is about 1.5 m away.
format: tofpilot-world/1
name: person
description: >-
  Braking in front of a dynamic obstacle (Müller et al., T-RO 2023, Results): the drone flies
  along +x over a 12 m open floor with steering off, as in the static braking test; a person
  waits 0.9 m to the side of the flight line at x = 6 m (outside the field of view) and, when
  the drone comes within 1.8 m of the spot in its path, jumps in at 2 m/s (0.45 s): the
  person appears in front of the drone at about 1.5 m.
floor_z_m: 0.0
floor_material: brown
run:
  vmax_mps: 1.0
  steering: false
  cruise_height_m: 0.6
  duration_s: 20
people:
  - name: jumper
    radius_m: 0.22
    height_m: 1.75
    speed_mps: 2.0
    material: brown
    waypoints: [[6.0, 0.9], [6.0, 0.0]]
    trigger_distance_m: 1.8
spawns:
  - position: [0.0, 0.0]
    yaw_deg: 0
regions:
  # The 12 m run, and the part of it beyond the person (the drone got past: a failed brake).
  - name: track
    polygon: [[-0.5, -2.0], [12.0, -2.0], [12.0, 2.0], [-0.5, 2.0], [-0.5, -2.0]]
  - name: beyond-person
    polygon: [[6.5, -2.0], [12.0, -2.0], [12.0, 2.0], [6.5, 2.0], [6.5, -2.0]]
