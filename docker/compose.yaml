# One service per process of a distributed run, on a network without multicast: every
# participant finds the others through the discovery server.
#   docker compose -f docker/compose.yaml up --build
# The run folder and the recording land in ./out on the host.
x-herding: &herding
  image: herding
  build: {context: .., dockerfile: docker/Dockerfile}
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /herding/docker/fastdds_udp.xml
    ROS_DISCOVERY_SERVER: 172.28.0.2:11811
  depends_on: [discovery]

services:
  discovery:
    image: herding
    build: {context: .., dockerfile: docker/Dockerfile}
    command: fastdds discovery -i 0 -l 172.28.0.2 -p 11811
    networks: {herding: {ipv4_address: 172.28.0.2}}
  world:
    <<: *herding
    command: herd_world scenarios/paper.yaml --domain 0 --out /out/paper --wait-readers 5 --join-timeout 120
    volumes: ["../out:/out"]
    networks: [herding]
  recorder:
    <<: *herding
    command: herd_logger record -o /out/paper.mcap --domain 0
    volumes: ["../out:/out"]
    networks: [herding]
  attacker:
    <<: *herding
    command: herd_attacker --domain 0 --join-timeout 120
    networks: [herding]
  d1:
    <<: *herding
    command: herd_defender --id d1 --domain 0 --join-timeout 120
    networks: [herding]
  d2:
    <<: *herding
    command: herd_defender --id d2 --domain 0 --join-timeout 120
    networks: [herding]
  d3:
    <<: *herding
    command: herd_defender --id d3 --domain 0 --join-timeout 120
    networks: [herding]

networks:
  herding:
    ipam:
      config: [{subnet: 172.28.0.0/24}]
