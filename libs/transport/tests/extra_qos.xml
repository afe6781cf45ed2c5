<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Test-only profiles, loaded after deploy/qos/amdtdc_qos.xml in the same process (Fast DDS
  keeps loaded profiles per process, so this file adds names and redefines none).
  test_loop_writer_1ms_deadline: loop_writer with the 1 ms offered deadline it does not ship
  with (see the note there), to check that loop_reader still matches such a writer.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="test_loop_writer_1ms_deadline">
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
        <!-- The 1 ms offered deadline that the control period calls for. -->
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>1000000</nanosec>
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
  </profiles>
</dds>
