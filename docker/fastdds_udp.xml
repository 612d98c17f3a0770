<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile for `--network lan` across containers or hosts: UDPv4 only. Without it
     Fast DDS also offers shared memory, which containers on one machine do not share.
     Use: FASTRTPS_DEFAULT_PROFILES_FILE=<this file> tofpilot ... --network lan
     tests/multihost_test.sh flies with this file. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="tofpilot_lan_udp_only" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>udp</transport_id></userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
