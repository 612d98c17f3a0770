# SPDX-License-Identifier: Apache-2.0
# Narrow pipe (paper, Results, "Narrow pipe"): a 4 m long cardboard pipe, 0.65 m wide inside.
format: tofpilot-world/1
name: pipe-65
description: >-
  Narrow pipe (Müller et al., T-RO 2023, Results): a 4 m long cardboard tunnel, two 1.2 m
  tall side walls 0.65 m apart (inner faces) under a cardboard roof; the drone takes off
  1.0 m before the entrance, centred and facing along the pipe. The paper passed 3/3 trials at 0.75 m,
  1/3 at 0.65 m and 0/3 at 0.55 m. Success = reaching region exit.
floor_z_m: 0.0
floor_material: brown
run:
  vmax_mps: 1.0
  steering: true
  cruise_height_m: 0.6
  duration_s: 40
  # Hand-placed take-off: up to 10 cm off the centre line and 20 deg off the pipe's axis.
  spawn_jitter_m: 0.1
  spawn_yaw_jitter_deg: 20
obstacles:
  # Wall centre lines at +-(0.65 / 2 + 0.025) so the inner faces are 0.65 m apart.
  - name: left-wall
    wall: {from: [1.0, 0.35], to: [5.0, 0.35], thickness: 0.05}
    z: [0.0, 1.2]
    material: brown
  - name: right-wall
    wall: {from: [1.0, -0.35], to: [5.0, -0.35], thickness: 0.05}
    z: [0.0, 1.2]
    material: brown
  # A pipe is closed: the roof is what the top rows see inside it.
  - name: roof
    box: {center: [3.0, 0.0], size: [4.0, 0.75]}
    z: [1.2, 1.23]
    material: brown
spawns:
  - position: [0.0, 0.0]
    yaw_deg: 0
regions:
  # 1 m x 2 m, starting 0.2 m past the far end of the pipe.
  - name: exit
    polygon: [[5.2, -1.0], [6.2, -1.0], [6.2, 1.0], [5.2, 1.0], [5.2, -1.0]]
  # The first 2.5 m inside the pipe: reached = the drone entered it.
  - name: inside
    polygon: [[1.5, -0.325], [4.0, -0.325], [4.0, 0.325], [1.5, 0.325], [1.5, -0.325]]
