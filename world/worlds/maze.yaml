# SPDX-License-Identifier: Apache-2.0
# Cardboard maze (paper, Results, "Flying in a room with static obstacles"): a closed room with
# cardboard obstacles 0.6-0.8 m tall, random take-off points, 1 m/s, 0.5 m cruise height.
format: tofpilot-world/1
name: maze
description: >-
  Flying in a room with static obstacles (Müller et al., T-RO 2023, Results): a closed 6 m x
  5 m room with white 2 m walls and nine cardboard obstacles (panels and boxes) between 0.6 m
  and 0.8 m tall, all passages at least 1 m wide. The paper started at random points, flew at
  vmax 1 m/s and 0.5 m height until the battery ran low (6'31" to 6'45", 206 m on average).
floor_z_m: 0.0
floor_material: brown
run:
  vmax_mps: 1.0
  steering: true
  cruise_height_m: 0.5
  duration_s: 480
  spawn_jitter_m: 0.1
  spawn_yaw_jitter_deg: 180
obstacles:
  # Room walls: inner faces at x = 0, x = 6, y = 0, y = 5; white, 2 m tall.
  - {name: wall-south, wall: {from: [-0.1, -0.05], to: [6.1, -0.05], thickness: 0.1}, z: [0, 2], material: white}
  - {name: wall-north, wall: {from: [-0.1, 5.05], to: [6.1, 5.05], thickness: 0.1}, z: [0, 2], material: white}
  - {name: wall-west, wall: {from: [-0.05, 0], to: [-0.05, 5], thickness: 0.1}, z: [0, 2], material: white}
  - {name: wall-east, wall: {from: [6.05, 0], to: [6.05, 5], thickness: 0.1}, z: [0, 2], material: white}
  # Cardboard panels, 5 cm thick; each either touches a wall or leaves >= 1 m.
  - {name: panel-south, wall: {from: [1.5, 0], to: [1.5, 1.6], thickness: 0.05}, z: [0, 0.8], material: brown}
  - {name: panel-north, wall: {from: [4.5, 5], to: [4.5, 3.4], thickness: 0.05}, z: [0, 0.8], material: brown}
  - {name: panel-west, wall: {from: [0, 3.5], to: [1.4, 3.5], thickness: 0.05}, z: [0, 0.6], material: brown}
  - {name: panel-east, wall: {from: [6, 1.5], to: [4.6, 1.5], thickness: 0.05}, z: [0, 0.6], material: brown}
  # Cardboard boxes.
  - {name: box-centre, box: {center: [3, 2.5], size: [1, 0.8]}, z: [0, 0.7], material: brown}
  - {name: box-south, box: {center: [3, 0.3], size: [0.6, 0.6]}, z: [0, 0.65], material: brown}
  - {name: box-north, box: {center: [3, 4.7], size: [0.6, 0.6]}, z: [0, 0.75], material: brown}
  - {name: crate-south-west, box: {center: [0.2, 0.2], size: [0.4, 0.4]}, z: [0, 0.6], material: brown}
  - {name: crate-north-east, box: {center: [5.8, 4.8], size: [0.4, 0.4]}, z: [0, 0.6], material: brown}
spawns:
  # Free spots, each >= 0.7 m from every obstacle (spawn_jitter_m adds up to 0.1 m per axis).
  - {position: [0.75, 1.5], yaw_deg: 90}
  - {position: [3.0, 1.35], yaw_deg: 0}
  - {position: [5.25, 2.5], yaw_deg: 90}
  - {position: [2.0, 4.2], yaw_deg: 180}
  - {position: [3.0, 3.65], yaw_deg: 0}
  - {position: [0.7, 4.25], yaw_deg: 0}
  # Four more for swarm flights (10 drones), the same clearances.
  - {position: [5.2, 0.75], yaw_deg: 180}
  - {position: [5.2, 3.9], yaw_deg: -90}
  - {position: [1.5, 2.5], yaw_deg: 0}
  - {position: [4.2, 2.5], yaw_deg: 90}
regions:
  - name: room
    polygon: [[0, 0], [6, 0], [6, 5], [0, 5], [0, 0]]
