# SPDX-License-Identifier: Apache-2.0
# Swarm scale test: 100 drones in a large, sparsely obstructed hall (no paper counterpart; it
# exercises the multi-drone engine, drone-drone encounters and throughput).
format: tofpilot-world/1
name: hall
description: >-
  Scale test for the multi-drone simulator (not a paper experiment): a 40 m x 40 m hall with
  white 4 m walls, a 5 m ceiling and 40 sparse brown cardboard pillars and boxes; 100 spawns
  on a 10 x 10 grid with 2.5 m spacing, clear of every obstacle.
floor_z_m: 0.0
ceiling_z_m: 5.0
floor_material: brown
ceiling_material: white
run:
  vmax_mps: 1.0
  steering: true
  cruise_height_m: 0.6
  duration_s: 120
  positioning: absolute   # a swarm room: Lighthouse-like positions in one frame
obstacles:
  # Hall walls: inner faces at x = 0, x = 40, y = 0, y = 40; white, 4 m tall.
  - {name: wall-south, wall: {from: [-0.2, -0.1], to: [40.2, -0.1], thickness: 0.2}, z: [0, 4], material: white}
  - {name: wall-north, wall: {from: [-0.2, 40.1], to: [40.2, 40.1], thickness: 0.2}, z: [0, 4], material: white}
  - {name: wall-west, wall: {from: [-0.1, 0], to: [-0.1, 40], thickness: 0.2}, z: [0, 4], material: white}
  - {name: wall-east, wall: {from: [40.1, 0], to: [40.1, 40], thickness: 0.2}, z: [0, 4], material: white}
  # Brown pillars (floor to ceiling) and boxes, seeded random layout: every centre >= 3 m
  # from the others and every footprint >= 0.8 m from each spawn.
  - {name: pillar-1, cylinder: {center: [17.94, 5.45], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-2, box: {center: [33.4, 11.24], size: [1.04, 0.78], yaw_deg: 75}, z: [0, 1.28], material: brown}
  - {name: pillar-3, cylinder: {center: [7.41, 28.44], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-4, box: {center: [24.46, 3.94], size: [0.98, 1.13], yaw_deg: 60}, z: [0, 1.06], material: brown}
  - {name: pillar-5, cylinder: {center: [35.75, 8], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-6, box: {center: [19.44, 34.86], size: [0.68, 0.96], yaw_deg: 15}, z: [0, 1.06], material: brown}
  - {name: pillar-7, cylinder: {center: [28.26, 7.31], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-8, box: {center: [31.28, 33.35], size: [0.84, 1.05], yaw_deg: 45}, z: [0, 0.97], material: brown}
  - {name: pillar-9, cylinder: {center: [33.93, 31.16], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-10, box: {center: [2.19, 7.3], size: [0.92, 0.63], yaw_deg: 75}, z: [0, 1.55], material: brown}
  - {name: pillar-11, cylinder: {center: [35.91, 22.19], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-12, box: {center: [7.34, 36.11], size: [0.65, 0.75], yaw_deg: 75}, z: [0, 1.08], material: brown}
  - {name: pillar-13, cylinder: {center: [3.75, 16.46], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-14, box: {center: [32.9, 5.18], size: [0.93, 0.52], yaw_deg: 15}, z: [0, 1.46], material: brown}
  - {name: pillar-15, cylinder: {center: [4.91, 32.33], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-16, box: {center: [15.8, 34.72], size: [0.81, 1.02], yaw_deg: 30}, z: [0, 1.36], material: brown}
  - {name: pillar-17, cylinder: {center: [34.43, 37.37], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-18, box: {center: [35.77, 14.37], size: [1.18, 0.76]}, z: [0, 1.49], material: brown}
  - {name: pillar-19, cylinder: {center: [5.04, 9.8], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-20, box: {center: [25.23, 10.03], size: [0.66, 0.63], yaw_deg: 30}, z: [0, 1.38], material: brown}
  - {name: pillar-21, cylinder: {center: [17.21, 22.4], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-22, box: {center: [5.25, 3.11], size: [0.59, 0.94], yaw_deg: 30}, z: [0, 1.39], material: brown}
  - {name: pillar-23, cylinder: {center: [4, 20.3], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-24, box: {center: [26.01, 37.3], size: [0.94, 1.15], yaw_deg: 60}, z: [0, 1.43], material: brown}
  - {name: pillar-25, cylinder: {center: [11.14, 22.4], radius: 0.3}, z: [0, 5], material: brown}
  - {name: box-26, box: {center: [10.03, 37.72], size: [0.87, 0.78], yaw_deg: 30}, z: [0, 1.22], material: brown}
  - {name: pillar-27, cylinder: {center: [24.16, 20.13], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-28, box: {center: [29.84, 36.92], size: [0.55, 0.99], yaw_deg: 60}, z: [0, 1.58], material: brown}
  - {name: pillar-29, cylinder: {center: [27.98, 25.16], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-30, box: {center: [33.65, 27.79], size: [0.72, 1.04], yaw_deg: 30}, z: [0, 1.27], material: brown}
  - {name: pillar-31, cylinder: {center: [10.1, 6.1], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-32, box: {center: [3.59, 37.97], size: [0.88, 0.64]}, z: [0, 1.34], material: brown}
  - {name: pillar-33, cylinder: {center: [27.6, 32.72], radius: 0.2}, z: [0, 5], material: brown}
  - {name: box-34, box: {center: [30.12, 12.43], size: [0.98, 0.8], yaw_deg: 75}, z: [0, 1.22], material: brown}
  - {name: pillar-35, cylinder: {center: [24.3, 34.18], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-36, box: {center: [24.28, 24.91], size: [0.53, 0.54], yaw_deg: 15}, z: [0, 1.39], material: brown}
  - {name: pillar-37, cylinder: {center: [14.62, 24.64], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-38, box: {center: [36.9, 18.69], size: [1.17, 0.52]}, z: [0, 0.94], material: brown}
  - {name: pillar-39, cylinder: {center: [20.16, 23.63], radius: 0.25}, z: [0, 5], material: brown}
  - {name: box-40, box: {center: [21.95, 15.04], size: [0.96, 0.58], yaw_deg: 15}, z: [0, 0.95], material: brown}
spawns:
  # 100 drones: x 8.75-31.25 m, y 8.75-31.25 m; drone i = row * 10 + column.
  - grid: {origin: [8.75, 8.75], count: [10, 10], spacing_m: [2.5, 2.5]}
    yaw_deg: 0
regions:
  - name: hall
    polygon: [[0, 0], [40, 0], [40, 40], [0, 40], [0, 0]]
