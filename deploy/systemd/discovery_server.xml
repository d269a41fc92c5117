<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Profile of the qvsim discovery server (qvsim-discovery-server.service, -x): UDPv4 only, on the
  server host's address. Replace 192.0.2.1 with that address (QVSIM_SERVER_ADDRESS). Once a
  profile is given, fast-discovery-server takes the discovery protocol from it: SERVER here.
  `qvsim run` writes the same profile into the run folder for the emulated hosts.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>qvsim_server_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>192.0.2.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="qvsim_discovery_server" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>qvsim_server_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
