# SPDX-License-Identifier: Apache-2.0
# Static braking test (paper, Results, "Braking in front of a static obstacle"): the drone takes
# off 3.5 m before a 1.2 m x 1.3 m cardboard board and flies straight at it without steering.
format: tofpilot-world/1
name: wall
description: >-
  Braking in front of a static obstacle (Müller et al., T-RO 2023, Results): a 1.2 m wide,
  1.3 m tall cardboard board whose near face is 3.5 m ahead of the take-off point; open space,
  no room walls, yaw-rate commands zeroed. Sweep run.vmax_mps over 1.0, 1.5, 2.0, 2.5 m/s.
floor_z_m: 0.0
floor_material: brown
run:
  vmax_mps: 1.0
  steering: false
  cruise_height_m: 0.6
  duration_s: 20
obstacles:
  - name: board
    # Near face at x = 3.5 m, 5 cm thick, centred on the flight line.
    box: {center: [3.525, 0.0], size: [0.05, 1.2], yaw_deg: 0}
    z: [0.0, 1.3]
    material: brown
spawns:
  - position: [0.0, 0.0]
    yaw_deg: 0
