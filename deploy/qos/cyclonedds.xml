<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS profile of the beliefguard services, loaded from TransportOptions::qos_file (same semantics as fastdds.xml).
     Cyclone 0.10 has no QoS profiles: the transport removes the two Beliefguard* sections and hands the rest to Cyclone. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- Between hosts (netns veth bridges, real clusters) participants discover each other by multicast; data
           and endpoint discovery go unicast. Not "default" (which adds a multicast data locator to every reader on
           a wired interface): matching such readers, libfastrtps 2.9 as Debian builds it (statistics on, asserts
           kept) sends to a reader locator it never opened and aborts in
           OutputTrafficManager::set_statistics_message_data (deploy/netns/README.md). -->
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery ports, so Fast DDS initial peers and Cyclone peers find each other too. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>

  <!-- TransportOptions::loopback: everything on 127.0.0.1 (tests, one host). lo has no multicast, so peers
       are found by unicast on the participant-index ports, which Fast DDS uses too. -->
  <BeliefguardLoopback>
    <Domain id="any">
      <General>
        <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
        <AllowMulticast>false</AllowMulticast>
      </General>
      <Discovery>
        <Peers><Peer address="127.0.0.1"/></Peers>
      </Discovery>
    </Domain>
  </BeliefguardLoopback>

  <!-- The paper's communication assumption (shared, noise-free, delay-free), per topic:
       reliable and deep history (nothing dropped); transient_local where a late joiner must catch up
       (status, belief, command, clock, the map and the markers; the map keeps its newest only); writers offer a 1 s AUTOMATIC lease so readers notice a dead peer.
       ROS-facing topics: shared ownership, readers request no lease and no deadline (a finite request
       would not match ROS 2 writers). Belief: exclusive ownership for replica hand-over; the owner's 500 ms
       liveliness lease hands the topic to the standby ~0.5 s after the owner dies (Cyclone 0.10 moves
       ownership on lost liveliness, not on a missed deadline); replicas re-publish every 200 ms while waiting.
       Readers request 1 s so Fast DDS belief writers (1 s lease, deadline-driven hand-over) still match.
       late_joiner_depth: what a writer keeps for a late reader (default: depth). A late replica, planner or
       arbiter needs the newest belief only; the whole 1000-belief history (~6 MB) took a restarted Cyclone
       replica seconds to receive, behind which the live snapshots queued, and filled each replica's memory. -->
  <BeliefguardQos>
    <Topic name="sensing"     reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="observation" reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="belief"      reliability="reliable" durability="transient_local" history="keep_last" depth="1000" ownership="exclusive"
           late_joiner_depth="1" lease_ms="500" reader_lease_ms="1000" deadline_ms="500" reader_deadline_ms="500"/>
    <Topic name="proposal"    reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="command"     reliability="reliable" durability="transient_local" history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="actuation"   reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="status"      reliability="reliable" durability="transient_local" history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="clock"       reliability="reliable" durability="transient_local" history="keep_last" depth="1000" ownership="shared"
           late_joiner_depth="16" lease_ms="1000"/>
    <Topic name="heartbeat"   reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
    <Topic name="map"         reliability="reliable" durability="transient_local" history="keep_last" depth="1"    ownership="shared" lease_ms="1000"/>
    <Topic name="interventions" reliability="reliable" durability="transient_local" history="keep_last" depth="1000" ownership="shared"
           late_joiner_depth="16" lease_ms="1000"/>
    <Topic name="diagnostics" reliability="reliable" durability="volatile"        history="keep_last" depth="1000" ownership="shared" lease_ms="1000"/>
  </BeliefguardQos>
</CycloneDDS>
