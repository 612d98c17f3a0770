# SPDX-License-Identifier: Apache-2.0
# tofpilot on Debian 12, built with the same recipe as a workstation: tools/setup installs the
# Debian packages (--no-install-recommends), then the default CMake preset builds `tofpilot`.
# Build from the repository root:  docker build -f docker/Dockerfile -t tofpilot .
# Not exercised by CI here (docker/README.md).
FROM debian:12
# tools/setup alone first, so the package layer is cached across source changes.
COPY tools/setup /src/tools/setup
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates \
 && /src/tools/setup && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN rm -rf build && cmake --preset default -DTOFPILOT_BUILD_TESTING=OFF -DTOFPILOT_BUILD_BENCHMARKS=OFF \
 && cmake --build --preset default --target tofpilot -j "$(nproc)"
# Fast DDS over UDP only across containers (they share no memory); LAN scope in compose.
ENV FASTRTPS_DEFAULT_PROFILES_FILE=/src/docker/fastdds_udp.xml
ENTRYPOINT ["/src/build/bin/tofpilot"]
CMD ["--help"]
