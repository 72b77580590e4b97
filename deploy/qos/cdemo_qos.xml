<?xml version="1.0" encoding="UTF-8" ?>
<!-- QoS of every cdemo topic. docs/topics.md explains each choice. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP on loopback only: no shared-memory segments to leak, no traffic off the host. -->
      <transport_descriptor>
        <transport_id>cdemo_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- A burst (a catch-up of thousands of corrections, a robot's queued submissions)
             must not overflow the default 208 KiB receive buffer: a lost datagram waits
             for the next heartbeat. Linux caps it at net.core.rmem_max. The send buffer
             stays at the default: a 4 MiB one halved the rate of waiting submitters. -->
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>48</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- UDP on every interface, for robots and a teacher laptop on one LAN. -->
      <transport_descriptor>
        <transport_id>cdemo_udp_lan</transport_id>
        <type>UDPv4</type>
        <!-- A burst (a catch-up of thousands of corrections, a robot's queued submissions)
             must not overflow the default 208 KiB receive buffer: a lost datagram waits
             for the next heartbeat. Linux caps it at net.core.rmem_max. The send buffer
             stays at the default: a 4 MiB one halved the rate of waiting submitters. -->
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>48</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="cdemo_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>cdemo_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>

    <participant profile_name="cdemo_lan">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>cdemo_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Through a Fast DDS discovery server, for networks without multicast (many Wi-Fi
         setups, VPNs): cdemo-discovery.service runs `fast-discovery-server -i 0 -l ADDRESS
         -p 11811`. Server id 0 has the GUID prefix below (id N: the third byte is N in
         hex); Fast DDS refuses a RemoteServer without it. The address is the server's on
         one host; on a network copy this profile with the server's address, or run
         cdemo_lan with ROS_DISCOVERY_SERVER=ADDRESS:11811 (docs/deployment.md). -->
    <participant profile_name="cdemo_ds_client">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>cdemo_udp_lan</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Requests, answers, submissions, replies, trial results: keyless event topics
         (idl/cdemo.idl), so a reader holds one instance whatever a peer writes, and
         no peer can exhaust max_instances. Both sides keep the newest 4096 samples:
         the reader's listener takes each sample as it arrives, so the depth only
         absorbs bursts; when a flood outpaces it, the oldest samples are dropped,
         never the writers blocked, and their clients retry (docs/topics.md). -->
    <data_writer profile_name="cdemo_command_writer">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- A sample that reaches a reader before the reader has matched this writer is
           dropped, and repaired only at the next heartbeat: at the default 3 s period
           the first answers after a station started came 3 s late (issue 14). A
           heartbeat is sent only while a sample is unacknowledged. -->
      <times>
        <initialHeartbeatDelay><nanosec>5000000</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><nanosec>2000000</nanosec></nackResponseDelay>
      </times>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_writer>
    <data_reader profile_name="cdemo_command_reader">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- Answer a heartbeat that shows a gap at once (default 5 ms), ask early (70 ms). -->
      <times>
        <initialAcknackDelay><nanosec>5000000</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><nanosec>1000000</nanosec></heartbeatResponseDelay>
      </times>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_reader>

    <!-- Committed corrections: the newest version of every correction, kept for late joiners. -->
    <!-- Committed corrections: a stream of versions, no history for late joiners (they
         catch up over cdemo/catch_up, docs/topics.md). The newest 4096 are kept for
         reliable repair; a reader that falls further behind loses the oldest, notices
         the gap in the contiguous revisions, and catches up. So the store's memory
         does not grow with the set and a reader that never acknowledges cannot block
         it. -->
    <data_writer profile_name="cdemo_corrections_writer">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Default heartbeats (3 s): a version lost while a reader matches is found by
           the reader's gap check within a second and fetched by catch-up. 50 ms
           heartbeats here made the store's DDS teardown hang after a flood in 1 run
           of 3 (Fast DDS 2.9.1 timer and WLP threads; docs/store.md). -->
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="cdemo_corrections_reader">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4096</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Status topics: the latest sample per key, with liveliness so silence is noticed. -->
    <data_writer profile_name="cdemo_status_writer">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><nanosec>500000000</nanosec></announcement_period>
        </liveliness>
      </qos>
      <!-- As for commands: a status lost while matching is repaired within 200 ms, not 3 s. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>200000000</nanosec></heartbeatPeriod>
      </times>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_writer>
    <!-- The store's status: as cdemo_status_writer, but its liveliness is asserted by
         the store's own status writes (every 500 ms), not by Fast DDS's event thread.
         Why: in Fast DDS 2.9 the automatic assertion takes the discovery (PDP) mutex on
         the event thread, which can deadlock with the receive thread removing a peer
         that held many instances (upstream: eProsima/Fast-DDS #4988/#5045, fixed in
         2.10.5, not in 2.9; docs/store.md, "Shutdown"). A store process has no
         AUTOMATIC writer, so it never runs that timer; and a store whose commit thread
         is stuck stops looking alive, which is the truth. -->
    <data_writer profile_name="cdemo_store_status_writer">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
        </liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_writer>
    <data_reader profile_name="cdemo_status_reader">
      <qos>
        <!-- No shared-memory segments: a killed process would leave them in /dev/shm. -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
        </liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
    </data_reader>
  </profiles>
</dds>
