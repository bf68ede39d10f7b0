<?xml version="1.0" encoding="UTF-8" ?>
<!-- UDP only, for processes on different hosts or containers: the shared-memory transport fails
     between containers (eProsima/Fast-DDS#2624) and must not be used across network namespaces.
     Use with FASTRTPS_DEFAULT_PROFILES_FILE=docker/fastdds_udp.xml. Discovery stays the default
     (multicast); for a network without multicast, also set ROS_DISCOVERY_SERVER=IP:PORT of a
     `fastdds discovery` server (see docker/README.md). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>herding_udp</transport_id>
      <type>UDPv4</type>
      <!-- 4 MB (capped at net.core.rmem_max): the default 208 KB overflowed at the world with
           100 agents and the kernel dropped commands (agents/dds/dds_entities.cpp says more). -->
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="herding_udp_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>herding_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
