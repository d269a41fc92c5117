<?xml version="1.0" encoding="UTF-8" ?>
<!--
  qvsim Cyclone DDS 0.10 configuration, loopback only (docs/dds.md, "Network rule").

  For tools run next to a simulation:
    CYCLONEDDS_URI=file://$PWD/deploy/qos/cyclonedds.xml ddsls -a
    CYCLONEDDS_URI=file://$PWD/deploy/qos/cyclonedds.xml ddsperf -D <domain> sub
  qvsim's own services do NOT read this file or CYCLONEDDS_URI: the Cyclone backend passes the
  same configuration to dds_create_domain, built from BusConfig.interfaces, and
  tests/bus/network_rule_test.cpp checks that this file says the same.

  multicast="true": Linux's lo lacks the MULTICAST flag, so Cyclone would otherwise turn
  multicast off and miss Fast DDS participants (docs/dds.md). For multi-host use, copy it and
  name the interface addresses.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="true"/>
      </Interfaces>
    </General>
  </Domain>
</CycloneDDS>
