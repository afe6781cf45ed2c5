#pragma once

#include <cstdint>
#include <string>

namespace amdtdc::transport {

/// The transport fault layer: message faults (amdtdc/common/fault_spec.hpp, FaultSpec::message)
/// applied by a writing process to the samples it sends, for fault-injection runs.
///
/// Off unless configured. The launcher of a fault-injection run sets the environment variable
/// AMDTDC_FAULTS of its children to `dt=<seconds>;<spec>;<spec>...`, e.g.
/// `dt=0.001;sensor:nan@5;command:drop=10%@4+2`; it is read once, at the first Write() of the
/// process. Without it Writer::Write costs one extra well-predicted branch. A malformed value
/// makes every Write() throw TransportError naming AMDTDC_FAULTS and quoting the parse error.
///
/// Sample k is at k × dt; a fault acts on the samples with T <= k × dt < T + D, or, without
/// +D, on the one with k = round(T / dt). By message type (whatever the topic):
/// - MeasurementMsg: sensor:dropout (not sent; Write returns true), sensor:stuck (disp, vel,
///   accel and applied_force repeat the last sample sent before the window), sensor:nan
///   (accel = quiet NaN), sensor:spike=X (accel += X).
/// - CommandMsg: command:drop=P% (dropped with probability P/100, by a hash of k and source:
///   the same samples every run), command:delay=Xms (sent X ms after Write() was called, in
///   order, from a thread of the writer; Write() returns at once; pending samples are
///   discarded when the writer is destroyed), command:corrupt (one bit of force_n flipped
///   after the CRC is computed: readers reject the sample and count it in rejected()).
/// - Every other message passes untouched; process faults (kill, stop, restart) are ignored.

/// Replaces what AMDTDC_FAULTS said (for tests): "" turns the layer off, otherwise the same
/// `dt=<seconds>;<spec>...` form. Resets FaultStats(). Throws TransportError for a malformed
/// list, leaving the configuration as it was.
void ConfigureFaults(const std::string& list_with_dt);

/// What the layer did to samples of this process since it was configured.
struct FaultCounters {
  std::uint64_t dropped = 0;    ///< not sent (sensor:dropout, command:drop)
  std::uint64_t delayed = 0;    ///< queued to be sent late (command:delay)
  std::uint64_t corrupted = 0;  ///< sent with a bit flipped (command:corrupt)
  std::uint64_t altered = 0;    ///< sent with changed values (sensor:stuck, nan, spike)
};
FaultCounters FaultStats();

}  // namespace amdtdc::transport
