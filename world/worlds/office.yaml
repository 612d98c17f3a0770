# SPDX-License-Identifier: Apache-2.0
# Office meeting room (paper, Results, "Reliability in an office", floor plan figure): an
# 11 m x 6 m meeting room with 7 tables, chairs, a jacket rack, a projector and closed doors.
format: tofpilot-world/1
name: office
description: >-
  Reliability in a real-world scenario (Müller et al., T-RO 2023, Results): an 11 m x 6 m
  meeting room with 7 tables, 14 chairs pushed in (chromed legs or columns, invisible to the
  ToF except near normal incidence or below about 0.5 m), a jacket rack, floor lamps on thin chromed
  stands, a projector cabinet, closed doors and a glass door; two people pass through now and
  then. The paper flew 20 flights for each vmax of 0.5, 1.0, 1.5 and 2.0 m/s (100, 80, 40 and
  10 % crash-free) at 0.4 m, as this world does.
floor_z_m: 0.0
ceiling_z_m: 2.6
floor_material: brown
ceiling_material: white
run:
  vmax_mps: 1.0
  steering: true
  cruise_height_m: 0.4
  duration_s: 480
  spawn_jitter_m: 0.15
  spawn_yaw_jitter_deg: 180
obstacles:
  # Room walls: inner faces at x = 0, x = 11, y = 0, y = 6; white, floor to ceiling.
  - {name: wall-south, wall: {from: [-0.1, -0.05], to: [11.1, -0.05], thickness: 0.1}, z: [0, 2.6], material: white}
  - {name: wall-west, wall: {from: [-0.05, 0], to: [-0.05, 6], thickness: 0.1}, z: [0, 2.6], material: white}
  # North wall with a 2 m partition to the corridor (x 7.5-9.5).
  - {name: wall-north-a, wall: {from: [-0.1, 6.05], to: [7.5, 6.05], thickness: 0.1}, z: [0, 2.6], material: white}
  - {name: partition, wall: {from: [7.5, 6.05], to: [9.5, 6.05], thickness: 0.1}, z: [0, 2.6], material: white}
  - {name: wall-north-b, wall: {from: [9.5, 6.05], to: [11.1, 6.05], thickness: 0.1}, z: [0, 2.6], material: white}
  # East wall with a glass door (y 2.2-3.2) under a white header.
  - {name: wall-east-a, wall: {from: [11.05, 0], to: [11.05, 2.2], thickness: 0.1}, z: [0, 2.6], material: white}
  - {name: glass-door, wall: {from: [11.01, 2.2], to: [11.01, 3.2], thickness: 0.02}, z: [0, 2.1], material: glass}
  - {name: door-header, wall: {from: [11.05, 2.2], to: [11.05, 3.2], thickness: 0.1}, z: [2.1, 2.6], material: white}
  - {name: wall-east-b, wall: {from: [11.05, 3.2], to: [11.05, 6], thickness: 0.1}, z: [0, 2.6], material: white}
  # Closed doors, flush with the inner wall face.
  - {name: door-west, box: {center: [-0.02, 4.8], size: [0.04, 0.9]}, z: [0, 2.05], material: white}
  - {name: door-south, box: {center: [10, -0.02], size: [0.9, 0.04]}, z: [0, 2.05], material: white}
  # Seven 1.6 m x 0.8 m tables: three blocks of two (routes of 1.4 m between blocks) and a
  # sideboard against the north wall. Tops 0.72-0.75 m, four metal legs each.
  - {name: table-1, box: {center: [2.5, 2.2], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-1-leg-1, cylinder: {center: [1.75, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-1-leg-2, cylinder: {center: [3.25, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-1-leg-3, cylinder: {center: [3.25, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-1-leg-4, cylinder: {center: [1.75, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-2, box: {center: [2.5, 3], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-2-leg-1, cylinder: {center: [1.75, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-2-leg-2, cylinder: {center: [3.25, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-2-leg-3, cylinder: {center: [3.25, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-2-leg-4, cylinder: {center: [1.75, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-3, box: {center: [5.5, 2.2], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-3-leg-1, cylinder: {center: [4.75, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-3-leg-2, cylinder: {center: [6.25, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-3-leg-3, cylinder: {center: [6.25, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-3-leg-4, cylinder: {center: [4.75, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-4, box: {center: [5.5, 3], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-4-leg-1, cylinder: {center: [4.75, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-4-leg-2, cylinder: {center: [6.25, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-4-leg-3, cylinder: {center: [6.25, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-4-leg-4, cylinder: {center: [4.75, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-5, box: {center: [8.5, 2.2], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-5-leg-1, cylinder: {center: [7.75, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-5-leg-2, cylinder: {center: [9.25, 1.85], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-5-leg-3, cylinder: {center: [9.25, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-5-leg-4, cylinder: {center: [7.75, 2.55], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-6, box: {center: [8.5, 3], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-6-leg-1, cylinder: {center: [7.75, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-6-leg-2, cylinder: {center: [9.25, 2.65], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-6-leg-3, cylinder: {center: [9.25, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-6-leg-4, cylinder: {center: [7.75, 3.35], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-7, box: {center: [5.5, 5.6], size: [1.6, 0.8]}, z: [0.72, 0.75], material: brown}
  - {name: table-7-leg-1, cylinder: {center: [4.75, 5.25], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-7-leg-2, cylinder: {center: [6.25, 5.25], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-7-leg-3, cylinder: {center: [6.25, 5.95], radius: 0.02}, z: [0, 0.72], material: metal}
  - {name: table-7-leg-4, cylinder: {center: [4.75, 5.95], radius: 0.02}, z: [0, 0.72], material: metal}
  # Fourteen chairs pushed in under the tables (a tidy meeting room): seat 0.42-0.48 m,
  # backrest 0.48-0.9 m on the side away from the table, then either four chromed legs or a
  # chromed column on a black star base.
  - {name: chair-1-seat, box: {center: [2.1, 1.75], size: [0.45, 0.45], yaw_deg: 90}, z: [0.42, 0.48], material: brown}
  - {name: chair-1-back, box: {center: [2.1, 1.545], size: [0.04, 0.45], yaw_deg: 90}, z: [0.48, 0.9], material: brown}
  - {name: chair-1-leg-1, cylinder: {center: [2.295, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-1-leg-2, cylinder: {center: [2.295, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-1-leg-3, cylinder: {center: [1.905, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-1-leg-4, cylinder: {center: [1.905, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-2-seat, box: {center: [2.1, 3.45], size: [0.45, 0.45], yaw_deg: -82}, z: [0.42, 0.48], material: brown}
  - {name: chair-2-back, box: {center: [2.071, 3.653], size: [0.04, 0.45], yaw_deg: -82}, z: [0.48, 0.9], material: brown}
  - {name: chair-2-leg-1, cylinder: {center: [1.88, 3.616], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-2-leg-2, cylinder: {center: [1.934, 3.23], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-2-leg-3, cylinder: {center: [2.32, 3.284], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-2-leg-4, cylinder: {center: [2.266, 3.67], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-3-seat, box: {center: [2.9, 1.75], size: [0.45, 0.45], yaw_deg: 84}, z: [0.42, 0.48], material: brown}
  - {name: chair-3-back, box: {center: [2.879, 1.546], size: [0.04, 0.45], yaw_deg: 84}, z: [0.48, 0.9], material: brown}
  - {name: chair-3-leg-1, cylinder: {center: [3.074, 1.536], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-3-leg-2, cylinder: {center: [3.114, 1.924], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-3-leg-3, cylinder: {center: [2.726, 1.964], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-3-leg-4, cylinder: {center: [2.686, 1.576], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-4-seat, box: {center: [2.9, 3.45], size: [0.45, 0.45], yaw_deg: -90}, z: [0.42, 0.48], material: brown}
  - {name: chair-4-back, box: {center: [2.9, 3.655], size: [0.04, 0.45], yaw_deg: -90}, z: [0.48, 0.9], material: brown}
  - {name: chair-4-leg-1, cylinder: {center: [2.705, 3.645], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-4-leg-2, cylinder: {center: [2.705, 3.255], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-4-leg-3, cylinder: {center: [3.095, 3.255], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-4-leg-4, cylinder: {center: [3.095, 3.645], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-5-seat, box: {center: [5.1, 1.75], size: [0.45, 0.45], yaw_deg: 100}, z: [0.42, 0.48], material: brown}
  - {name: chair-5-back, box: {center: [5.136, 1.548], size: [0.04, 0.45], yaw_deg: 100}, z: [0.48, 0.9], material: brown}
  - {name: chair-5-column, cylinder: {center: [5.1, 1.75], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-5-base, cylinder: {center: [5.1, 1.75], radius: 0.3}, z: [0, 0.05], material: black}
  - {name: chair-6-seat, box: {center: [5.1, 3.45], size: [0.45, 0.45], yaw_deg: -90}, z: [0.42, 0.48], material: brown}
  - {name: chair-6-back, box: {center: [5.1, 3.655], size: [0.04, 0.45], yaw_deg: -90}, z: [0.48, 0.9], material: brown}
  - {name: chair-6-column, cylinder: {center: [5.1, 3.45], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-6-base, cylinder: {center: [5.1, 3.45], radius: 0.3}, z: [0, 0.05], material: black}
  - {name: chair-7-seat, box: {center: [5.9, 1.75], size: [0.45, 0.45], yaw_deg: 82}, z: [0.42, 0.48], material: brown}
  - {name: chair-7-back, box: {center: [5.871, 1.547], size: [0.04, 0.45], yaw_deg: 82}, z: [0.48, 0.9], material: brown}
  - {name: chair-7-column, cylinder: {center: [5.9, 1.75], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-7-base, cylinder: {center: [5.9, 1.75], radius: 0.3}, z: [0, 0.05], material: black}
  - {name: chair-8-seat, box: {center: [5.9, 3.45], size: [0.45, 0.45], yaw_deg: -90}, z: [0.42, 0.48], material: brown}
  - {name: chair-8-back, box: {center: [5.9, 3.655], size: [0.04, 0.45], yaw_deg: -90}, z: [0.48, 0.9], material: brown}
  - {name: chair-8-column, cylinder: {center: [5.9, 3.45], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-8-base, cylinder: {center: [5.9, 3.45], radius: 0.3}, z: [0, 0.05], material: black}
  - {name: chair-9-seat, box: {center: [8.1, 1.75], size: [0.45, 0.45], yaw_deg: 90}, z: [0.42, 0.48], material: brown}
  - {name: chair-9-back, box: {center: [8.1, 1.545], size: [0.04, 0.45], yaw_deg: 90}, z: [0.48, 0.9], material: brown}
  - {name: chair-9-leg-1, cylinder: {center: [8.295, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-9-leg-2, cylinder: {center: [8.295, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-9-leg-3, cylinder: {center: [7.905, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-9-leg-4, cylinder: {center: [7.905, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-10-seat, box: {center: [8.1, 3.45], size: [0.45, 0.45], yaw_deg: -85}, z: [0.42, 0.48], material: brown}
  - {name: chair-10-back, box: {center: [8.082, 3.654], size: [0.04, 0.45], yaw_deg: -85}, z: [0.48, 0.9], material: brown}
  - {name: chair-10-leg-1, cylinder: {center: [7.889, 3.627], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-10-leg-2, cylinder: {center: [7.923, 3.239], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-10-leg-3, cylinder: {center: [8.311, 3.273], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-10-leg-4, cylinder: {center: [8.277, 3.661], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-11-seat, box: {center: [8.9, 1.75], size: [0.45, 0.45], yaw_deg: 90}, z: [0.42, 0.48], material: brown}
  - {name: chair-11-back, box: {center: [8.9, 1.545], size: [0.04, 0.45], yaw_deg: 90}, z: [0.48, 0.9], material: brown}
  - {name: chair-11-leg-1, cylinder: {center: [9.095, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-11-leg-2, cylinder: {center: [9.095, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-11-leg-3, cylinder: {center: [8.705, 1.945], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-11-leg-4, cylinder: {center: [8.705, 1.555], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-12-seat, box: {center: [8.9, 3.45], size: [0.45, 0.45], yaw_deg: -102}, z: [0.42, 0.48], material: brown}
  - {name: chair-12-back, box: {center: [8.943, 3.651], size: [0.04, 0.45], yaw_deg: -102}, z: [0.48, 0.9], material: brown}
  - {name: chair-12-leg-1, cylinder: {center: [8.75, 3.681], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-12-leg-2, cylinder: {center: [8.669, 3.3], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-12-leg-3, cylinder: {center: [9.05, 3.219], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-12-leg-4, cylinder: {center: [9.131, 3.6], radius: 0.012}, z: [0, 0.42], material: metal}
  - {name: chair-13-seat, box: {center: [1.65, 2.6], size: [0.45, 0.45]}, z: [0.42, 0.48], material: brown}
  - {name: chair-13-back, box: {center: [1.445, 2.6], size: [0.04, 0.45]}, z: [0.48, 0.9], material: brown}
  - {name: chair-13-column, cylinder: {center: [1.65, 2.6], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-13-base, cylinder: {center: [1.65, 2.6], radius: 0.3}, z: [0, 0.05], material: black}
  - {name: chair-14-seat, box: {center: [9.35, 2.6], size: [0.45, 0.45], yaw_deg: 180}, z: [0.42, 0.48], material: brown}
  - {name: chair-14-back, box: {center: [9.555, 2.6], size: [0.04, 0.45], yaw_deg: 180}, z: [0.48, 0.9], material: brown}
  - {name: chair-14-column, cylinder: {center: [9.35, 2.6], radius: 0.025}, z: [0.05, 0.42], material: metal}
  - {name: chair-14-base, cylinder: {center: [9.35, 2.6], radius: 0.3}, z: [0, 0.05], material: black}
  # Jacket rack in the south-west corner: chromed pole, black base, coats 0.9-1.6 m.
  - {name: rack-pole, cylinder: {center: [0.5, 0.5], radius: 0.015}, z: [0, 1.7], material: metal}
  - {name: rack-base, cylinder: {center: [0.5, 0.5], radius: 0.25}, z: [0, 0.03], material: black}
  - {name: rack-coat-black, box: {center: [0.5, 0.4], size: [0.5, 0.2]}, z: [0.9, 1.6], material: black}
  - {name: rack-coat-brown, box: {center: [0.5, 0.6], size: [0.45, 0.2]}, z: [1, 1.6], material: brown}
  # Thin chromed stands that the ToF sees only when close: two floor lamps, taller than the
  # flight height.
  - {name: lamp-1-pole, cylinder: {center: [3.9, 5.55], radius: 0.012}, z: [0, 1.6], material: metal}
  - {name: lamp-1-base, cylinder: {center: [3.9, 5.55], radius: 0.15}, z: [0, 0.03], material: black}
  - {name: lamp-1-shade, cylinder: {center: [3.9, 5.55], radius: 0.2}, z: [1.6, 1.85], material: white}
  - {name: lamp-2-pole, cylinder: {center: [10.5, 0.45], radius: 0.012}, z: [0, 1.6], material: metal}
  - {name: lamp-2-base, cylinder: {center: [10.5, 0.45], radius: 0.15}, z: [0, 0.03], material: black}
  - {name: lamp-2-shade, cylinder: {center: [10.5, 0.45], radius: 0.2}, z: [1.6, 1.85], material: white}
  # Projector cabinet in the north-east corner, the projector on top.
  - {name: projector-cabinet, box: {center: [10.6, 5.65], size: [0.8, 0.7]}, z: [0, 1], material: brown}
  - {name: projector, box: {center: [10.6, 5.6], size: [0.35, 0.3]}, z: [1, 1.12], material: black}
people:
  # People pass through now and then (paper: "Occasionally, people pass through the meeting
  # room"): in at the west door, along the free north route, back along the free south route,
  # out again, then a few minutes elsewhere. The doors are closed for the drone only.
  - name: visitor-north
    radius_m: 0.2
    height_m: 1.75
    speed_mps: 1.1
    material: brown
    waypoints: [[-0.8, 4.8], [0.6, 4.65], [10.3, 4.65], [10.4, 1.0], [1.6, 0.6], [0.6, 4.65]]
    loop: true
    start_delay_s: 40
    dwell_s: 150
  # Comes in at the south door, walks the south route to the west end and back out.
  - name: visitor-south
    radius_m: 0.2
    height_m: 1.7
    speed_mps: 1.0
    material: black
    waypoints: [[10.0, -0.8], [10.0, 0.6], [1.6, 0.6], [10.0, 0.6]]
    loop: true
    start_delay_s: 120
    dwell_s: 200
spawns:
  # In the gaps between the table blocks and at the room's ends, >= 0.5 m from furniture and
  # from the people's paths.
  - {position: [0.6, 2.6], yaw_deg: 90}
  - {position: [4.0, 2.0], yaw_deg: 90}
  - {position: [4.0, 3.3], yaw_deg: -90}
  - {position: [7.0, 2.0], yaw_deg: 90}
  - {position: [7.0, 3.3], yaw_deg: -90}
  - {position: [10.4, 2.6], yaw_deg: 180}
  - {position: [0.6, 1.6], yaw_deg: 0}
regions:
  - name: room
    polygon: [[0, 0], [11, 0], [11, 6], [0, 6], [0, 0]]
