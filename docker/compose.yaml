# SPDX-License-Identifier: Apache-2.0
# The closed loop as three containers on one network, discovering each other with the LAN
# scope (multicast on the compose network): the simulator (3 drones in the maze, real time),
# the avoidance participant and the ground monitor.
#   docker compose -f docker/compose.yaml up --build      (Ctrl-C stops all three)
# Not exercised by CI here (docker/README.md); tests/multihost_test.sh flies the same
# three-host set-up with network namespaces.
name: tofpilot
services:
  sim:
    build: {context: .., dockerfile: docker/Dockerfile}
    image: tofpilot
    command: [sim, serve, --world, maze, --drones, "3", --realtime, --positioning, absolute,
              --network, lan]
    networks: [tofpilot]
    stop_signal: SIGINT
  avoid:
    image: tofpilot
    depends_on: [sim]
    command: [avoid, --network, lan, --cruise-height, "0.5"]
    networks: [tofpilot]
    stop_signal: SIGINT
  ground:
    image: tofpilot
    depends_on: [sim]
    command: [ground, monitor, --network, lan, --interval, "2"]
    networks: [tofpilot]
    tty: true
    stop_signal: SIGINT
networks:
  tofpilot: {driver: bridge}
