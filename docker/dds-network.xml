<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile for containers on one network (docker/compose.yaml): UDPv4 on every
     interface of the container, default multicast discovery on the compose network, no shared
     memory (containers do not share /dev/shm). Chosen with FASTRTPS_DEFAULT_PROFILES_FILE;
     without it gaitopt's programs stay on loopback. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>network_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="container_network" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>network_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>300000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
