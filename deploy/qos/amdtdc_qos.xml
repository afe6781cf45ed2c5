<?xml version="1.0" encoding="UTF-8" ?>
<!--
  amdtdc QoS profiles for Fast DDS 2.9, loaded by libs/transport (Participant). One profile per
  topic role; the names are those of amdtdc/transport/participant.hpp (namespace profile).
  Which file is loaded: ParticipantOptions::qos_file, else $AMDTDC_QOS_FILE, else this file
  found from the executable (build/bin/../../deploy/qos) or the source tree.

  Fast DDS keeps loaded profiles per process: a second file that redefines one of these names
  is rejected, so a test or tool that needs other values uses other profile names.

  The control period is 1 ms. Durations below are written as sec + nanosec.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <!--
      No intraprocess shortcut: endpoints of one process talk over the transport like any other.
      Seen with 2.9.1: with the default (FULL), a sample that a full KEEP_ALL reader refused was
      never delivered again once the reader had room (wind flow control stalled for good when
      the wind writer and the plant's reader shared a process). Over UDP the same exchange is
      repaired within a heartbeat period. This setting is per process, and in-process tests then
      exercise the deployed path.
    -->
    <library_settings>
      <intraprocess_delivery>OFF</intraprocess_delivery>
    </library_settings>

    <!--
      UDPv4 only: no built-in transports (their SHM transport maps files in /dev/shm, which a
      kill -9 leaves behind) and data-sharing OFF on every endpoint (it maps segments there
      too). Measured between two processes on one of these 2-core VMs (48-byte sample, 1 kHz
      ping-pong, RELIABLE, 10 runs x 5000 round trips each, libs/transport/README.md), median
      over runs: UDP p50 220 us, p99 493 us, p99.9 1470 us; SHM p50 203 us, p99 479 us, p99.9
      1934 us. SHM saves ~17 us at the median and nothing in the tail, so UDP it is: no files
      in /dev/shm to clean up after a crash, and the same transport on one host and between
      hosts or network namespaces.
    -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>amdtdc_udpv4</transport_id>
        <type>UDPv4</type>
        <!-- Bigger socket buffers than the OS default: a burst of lockstep samples or a large
             wind block must not be dropped by the kernel (a drop costs a NACK round trip). -->
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="amdtdc_participant">
      <rtps>
        <!-- Replaced by ParticipantOptions::name ("amdtdc-plant", ...). -->
        <name>amdtdc</name>
        <!-- No built-in transports (they include SHM): only the UDPv4 descriptor above. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>amdtdc_udpv4</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A peer that stops announcing is dropped after 3 s instead of the default 20 s:
                 the supervisor's judgement of a dead service must not wait for DDS (and a
                 crashed writer's AUTOMATIC liveliness is only reported at this lease in 2.9). -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <!-- Announce every 1 s: two announcements may be lost before the 3 s lease ends. -->
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
            <!-- Fast start-up discovery: 5 announcements 50 ms apart. -->
            <initialAnnouncements>
              <count>5</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      Loop topics: plant output, measurement, command (1 kHz, fixed-size samples).
    -->
    <!--
      Realtime loop profiles (plant output, measurement, command at 1 kHz): best effort.
    -->
    <data_writer profile_name="loop_writer">
      <topic>
        <!-- KEEP_LAST: a full history overwrites its oldest sample, so write() never waits for
             a slow or absent reader. Depth 8 = 8 periods of repair window for a lost sample,
             more than the lockstep loop ever has in flight (one sample per hop). -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- One instance (unkeyed), everything allocated up front. -->
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- BEST_EFFORT in realtime: at 1 kHz a repaired sample would come too late to act on,
             the next one supersedes it, and a loss (rare on one host) is counted as a lost
             command. Measured here, realtime loop 10 s: RELIABLE p50 305 µs, p99.9 958 µs,
             29 late, and 8-9 heap allocations per write inside Fast DDS 2.9's StatefulWriter;
             BEST_EFFORT p50 218 µs, p99.9 489 µs, 0 late, 0 allocations per loop iteration. -->
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <!-- VOLATILE: best effort keeps nothing for repairs, so the 2.9.1 deadlock of a
             reliable VOLATILE writer (see loop_writer_lockstep) cannot occur. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Offered deadline 2 ms = two control periods: the middleware's own check that the
             stream is alive, cheap at 2 ms (at 1 ms Fast DDS 2.9 re-arms the deadline timer
             with the remaining time rounded down to whole ms, 0 ms, and its event thread fires
             continuously: measured +0.3 core per loop writer, writing or silent, and 70 000
             reported misses for 6 000 samples sent on time; at 2 ms it costs nothing while
             writing and 3 % of a core while silent). Readers request none, which matches any
             offer (offered <= requested); one
             missed period is counted by the services (DeadlineCounter, docs/distributed.md). -->
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>2000000</nanosec>
          </period>
        </deadline>
        <!-- Sent from the caller's thread in write(): no hand-off to another thread. -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <!-- Data-sharing would map segments in /dev/shm; UDP only (see the transport note). -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Best effort: no heartbeats, no NACKs. -->
      <!-- Fixed-size type: payloads allocated once at creation, none per sample. -->
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>


    <data_reader profile_name="loop_reader">
      <topic>
        <!-- The service takes every sample as it arrives; 8 covers a burst. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <!-- VOLATILE: a late joiner starts from the next sample (the writer's TRANSIENT_LOCAL
             history is not handed to it). -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- No requested deadline (infinite), on purpose. It matches any offered deadline
             (offered <= requested; the tests match it with a 1 ms writer). A requested 1 ms
             deadline storms in Fast DDS 2.9 (timer re-armed rounded down to 0 ms). Measured,
             reader process CPU per 2 s: 1 ms deadline 559 ms while the writer sends at 1 kHz
             and 521 ms while it is stopped (SIGSTOP); no deadline 101 ms and 1 ms. Services
             count missed periods themselves from sample numbers and the clock. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Best effort: nothing to acknowledge. -->
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!--
      Lockstep loop profiles: the same topics, RELIABLE, because the plant waits for command k
      and every sample must arrive.
    -->
    <data_writer profile_name="loop_writer_lockstep">
      <topic>
        <!-- KEEP_LAST: a full history overwrites its oldest sample, so write() never waits for
             a slow or absent reader. Depth 8 = 8 periods of repair window for a lost sample,
             more than the lockstep loop ever has in flight (one sample per hop). -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <!-- One instance (unkeyed), everything allocated up front. -->
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- RELIABLE: lockstep needs every command, and a rare loss is repaired from the
             history. Cannot block the writer because the history is KEEP_LAST (above). -->
        <reliability>
          <kind>RELIABLE</kind>
          <!-- write() waits at most one period for the writer's lock, then refuses the sample
               (Writer::Write returns false, the service counts it) instead of stalling. -->
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>1000000</nanosec>
          </max_blocking_time>
        </reliability>
        <!-- TRANSIENT_LOCAL on the writer only, to avoid a Fast DDS 2.9.1 deadlock (fixed
             upstream in 2.10+, eProsima/Fast-DDS#3468 and #5432): a VOLATILE writer drops
             samples once all readers acknowledged them, and when that happens inside the
             removal of a reader (a reader deleted or its process stopping) while repairs are
             queued on the flow-controller thread, the two lock each other forever. Seen here
             in 7 of 40 runs of the non-blocking tests. A TRANSIENT_LOCAL writer keeps its
             (KEEP_LAST, bounded) history instead. The readers stay VOLATILE, so they get no
             old samples on joining: only live samples matter in the loop. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <!-- Offered deadline 2 ms = two control periods: the middleware's own check that the
             stream is alive, cheap at 2 ms (the 2.9 timer storms at 1 ms: see loop_writer); one
             missed period is counted by the services (DeadlineCounter, docs/distributed.md). -->
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>2000000</nanosec>
          </period>
        </deadline>
        <!-- Sent from the caller's thread in write(): no hand-off to another thread. -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <!-- Data-sharing would map segments in /dev/shm; UDP only (see the transport note). -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <!-- Heartbeat every 5 ms while samples are unacknowledged (default 3 s): a lost sample is
             found and repaired within a few periods, while it is still in the history. -->
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </heartbeatPeriod>
        <!-- Answer a NACK at once (default 5 ms). -->
        <nackResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackResponseDelay>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackSupressionDuration>
      </times>
      <!-- Fixed-size type: payloads allocated once at creation, none per sample. -->
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="loop_reader_lockstep">
      <topic>
        <!-- The service takes every sample as it arrives; 8 covers a burst of repairs. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- VOLATILE: a late joiner starts from the next sample (the writer's TRANSIENT_LOCAL
             history is not handed to it). -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- No requested deadline (infinite), on purpose. It matches any offered deadline
             (offered <= requested; the tests match it with a 1 ms writer). A requested 1 ms
             deadline storms in Fast DDS 2.9 (timer re-armed rounded down to 0 ms). Measured,
             reader process CPU per 2 s: 1 ms deadline 559 ms while the writer sends at 1 kHz
             and 521 ms while it is stopped (SIGSTOP); no deadline 101 ms and 1 ms. Services
             count missed periods themselves from sample numbers and the clock. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <!-- NACK a gap at once (default 5 ms), so the repair lands within a period or two. -->
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!--
      amdtdc-recorder on the loop topics, either pacing: every sample, and never a cost to the
      loop. BEST_EFFORT matches both the best-effort realtime writers and the reliable lockstep
      ones, and sends no ACKNACKs, so a recorder that falls behind can neither make a writer
      wait nor make it resend (a reliable reader would hold the lockstep writers' KEEP_LAST
      history hostage to its own pace). The price: a sample the network drops is not repaired;
      on one host that does not happen while the socket buffer has room.
    -->
    <data_reader profile_name="recorder_loop_reader">
      <topic>
        <!-- Deep: the recorder's and the dashboard's takers run at normal priority beside the
             SCHED_FIFO loop and may be descheduled for a while; lockstep bursts thousands of samples a second.
             4096 samples = 4 s of realtime or ~0.5 s of lockstep before the oldest is
             overwritten (the recorder counts that as missing_k in index.json). -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4096</depth>
        </historyQos>
        <!-- Explicit: the defaults (max_samples_per_instance 400) are below the depth. -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <!-- VOLATILE: matches every writer; the lockstep writers' TRANSIENT_LOCAL history is
             not handed over (it would be a few stale samples from before the recorder joined). -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- No requested deadline: see loop_reader (the 2.9 timer storms at 1 ms). -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Fixed-size types: 256 samples allocated up front, more (up to 4096) only if a
           backlog builds. -->
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- Dashboards, recorders, the launcher: any topic, never allowed to push back. -->
    <data_reader profile_name="monitor_reader">
      <topic>
        <!-- Only the newest sample matters to a display. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <!-- BEST_EFFORT matches a RELIABLE writer and never sends ACKNACKs, so a slow monitor
             can neither block a writer nor make it resend. -->
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <!-- VOLATILE matches every writer and is never handed old samples. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Variable-size types too (plant state, status): grow the payload when needed. -->
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Wind load blocks: wind service -> plant. Flow control: in lockstep the plant runs faster
      than real time and the wind service must not run away from it, nor may blocks be lost.
    -->
    <data_writer profile_name="wind_writer">
      <topic>
        <!-- KEEP_ALL with at most 16 blocks unacknowledged: write() waits for the plant to
             acknowledge the oldest block when 16 are outstanding. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>16</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <!-- Wait at most 100 ms, then Writer::Write returns false and the wind service
               retries (it can check its stop flag in between). -->
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </max_blocking_time>
        </reliability>
        <!-- TRANSIENT_LOCAL for the same 2.9.1 deadlock as loop_writer (a refusing KEEP_ALL
             reader means repairs are queued often); wind_reader stays VOLATILE. When the
             history is full, write() removes the oldest block once every reader has
             acknowledged it, so the pacing is unchanged. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <!-- Acknowledgements free the history: ask for them often. -->
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
        <nackResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackResponseDelay>
      </times>
      <!-- The block length is chosen by the wind service: payloads grow on demand. -->
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <!-- Only the plant reads wind with this profile (monitors use monitor_reader). -->
    <data_reader profile_name="wind_reader">
      <topic>
        <!-- KEEP_ALL bounded to 16 blocks: when the plant has not taken them, further blocks are
             refused and resent later, which is what paces the wind writer. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>16</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Heartbeat (keyed by service) and supervisor status: a late joiner (dashboard, restarted
      supervisor) must see the current state at once, and only the current state matters.
    -->
    <data_writer profile_name="status_writer">
      <topic>
        <!-- KEEP_LAST 1 per instance: the newest heartbeat of the service / the newest status;
             never blocks (written every 100 ms, overwritten by the next). -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- TRANSIENT_LOCAL: the writer keeps its latest sample for readers that join later. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="status_reader">
      <topic>
        <!-- Per instance: the latest heartbeat of each service, the latest status. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- TRANSIENT_LOCAL: ask matched writers for their history on joining. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Directives (start, stop): rare, must arrive, and a service that starts late must still see
      the last orders. Receivers judge staleness by seq and t_ns.
    -->
    <data_writer profile_name="directive_writer">
      <topic>
        <!-- The last 4 directives: a start followed quickly by a stop both survive. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="directive_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Events (alarms, mode transitions, injected faults): rare, bursty during a fault, and the
      safety record of a run, so reliable with room for a burst. VOLATILE: an event is news
      when it happens; the current state is on the status topic (TRANSIENT_LOCAL).
    -->
    <data_writer profile_name="event_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>256</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>20000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="event_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1024</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

  </profiles>
</dds>
