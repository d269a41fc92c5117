<?xml version="1.0" encoding="UTF-8" ?>
<!--
  qvsim Fast DDS 2.9 participant profile, loopback only (docs/dds.md, "Network rule").

  For tools run next to a simulation (your own Fast DDS programs, `fastdds` CLI helpers):
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/qos/fastdds_profiles.xml <tool>
  Programs must load profiles first (load_profiles() or create_participant_with_profile), or
  the file is ignored (dds_notes.md pitfall 6). qvsim's own services do NOT read this file: the
  Fast DDS backend builds the same participant in code from BusConfig.interfaces, and
  tests/bus/network_rule_test.cpp checks that this file says the same.

  UDPv4 only, whitelisted to 127.0.0.1; the built-in transports (UDP on every interface and
  shared memory) are off. For multi-host use, copy it and name the interface addresses.
  Per-topic QoS is not here: it lives in qvsim_qos.yaml and is applied in code.

  initialAnnouncements (issue 17, docs/performance.md "Start-up"): 20 SPDP announcements 50 ms
  apart instead of 5 at 100 ms. A Fast DDS participant does not answer another's first
  announcement, so one that started after a peer's initial burst learnt of it only at its next
  periodic announcement (1 s): a Fast DDS run's first tick came 1.7 s after launch in 2 of 3
  starts, 0.64 s with this alone (median of 3, load 5-10), 0.51 s with the launcher's spawn of
  every process at once.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>qvsim_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="qvsim_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>qvsim_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
