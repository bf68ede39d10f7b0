# The project on Debian 12 with Debian's packages only; one image for every process.
#   docker build -f docker/Dockerfile -t herding .
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends \
      cmake g++ make pkg-config libeigen3-dev libyaml-cpp-dev libgtest-dev libcli11-dev \
      nlohmann-json3-dev libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /herding
COPY CMakeLists.txt ./
COPY common common
COPY idl idl
COPY agents agents
COPY tools tools
COPY tests tests
COPY scenarios scenarios
COPY docker docker
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHERDING_BUILD_TESTS=OFF && cmake --build build -j2
ENV PATH=/herding/build/bin:$PATH
# UDP only between containers: shared memory fails across them (eProsima/Fast-DDS#2624).
ENV FASTRTPS_DEFAULT_PROFILES_FILE=/herding/docker/fastdds_udp.xml
