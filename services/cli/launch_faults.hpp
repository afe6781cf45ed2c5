#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/fault_spec.hpp"
#include "amdtdc/common/json.hpp"
#include "amdtdc/faults/outcome.hpp"
#include "amdtdc/transport/participant.hpp"
#include "launch.hpp"

namespace amdtdc::cli {

/// What one injected fault did (libs/faults: evaluated from the run's events and the plant's
/// record).
using FaultOutcome = faults::Outcome;

/// The faults of one `amdtdc launch --fault ...` run: exports the message faults to the
/// services' fault layer, injects the process faults on time, gathers every event, and
/// evaluates each fault.
class FaultRun {
 public:
  FaultRun(std::vector<fault::FaultSpec> faults, double dt_s);
  bool active() const { return !injections_.empty(); }
  /// Sets AMDTDC_FAULTS for the child processes (only when there are message faults).
  void ExportToChildren() const;
  void TakeEvents(transport::Reader<transport::EventMsg>& r);
  /// The actuator's mode at loop time t_s (from the plant's outputs).
  void NoteActuator(double t_s, std::uint8_t mode);
  /// Injects the process faults that are due at loop time t_s, into a healthy system: at T,
  /// or as soon after as the actuator has been ACTIVE for 0.3 s (at most 3 s later); the time
  /// it happened is the fault's injected_at_s. Announces every fault as an event.
  void Poll(double t_s, ProcessGroup& group, transport::Writer<transport::EventMsg>& events);
  /// True once the plant was killed by a fault and the others had a second to react.
  bool PlantGone() const;
  bool plant_killed() const { return plant_killed_; }
  /// Continues stopped processes before the run is stopped.
  void Finish(ProcessGroup& group);
  /// Evaluates every fault against the plant's record (plant.csv) and the uncontrolled twin.
  /// uncontrolled_disp is decimated: one value every `every` samples.
  void Evaluate(const NumericTable& rec, const std::vector<double>& uncontrolled_accel,
                const std::vector<double>& uncontrolled_disp = {}, int every = 1);
  /// summary.json: supervisor.transitions, faults, alarms (evaluates first).
  void WriteJson(JsonWriter& j, const NumericTable& rec,
                 const std::vector<double>& uncontrolled_accel,
                 const std::vector<double>& uncontrolled_disp, int every, double force_limit_n);
  /// A run whose plant was killed has no results to show: summary.json says why, with the
  /// transitions and faults.
  int WritePlantLostSummary(const std::filesystem::path& dir, const std::string& mode, int domain);
  void PrintTable() const;
  const std::vector<FaultOutcome>& outcomes() const { return outcomes_; }
  /// summary.json: supervisor.transitions, alarms and events heard (a site's coordinator adds
  /// them to the plant host's results).
  void WriteTransitions(JsonWriter& j) const;
  /// Codes of the info events seen (standby_takeover, supervisor_recovered, ...).
  std::vector<std::string> InfoCodes() const;

 private:
  struct Injection {
    fault::FaultSpec spec;
    double injected_at_s = -1;
    bool announced = false;
    bool done = false;
    bool continued = false;
    /// When a stop was injected, on the wall clock: its duration is wall time, since a stopped
    /// plant stops the simulated clock too.
    std::chrono::steady_clock::time_point stopped_at{};
  };
  void WriteFaults(JsonWriter& j) const;

  std::vector<Injection> injections_;
  double dt_s_;
  std::vector<transport::EventMsg> events_;
  bool plant_killed_ = false;
  double active_since_s_ = -1;  ///< the actuator ACTIVE without a break since, −1: not now
  std::chrono::steady_clock::time_point plant_killed_wall_;
  std::uint64_t event_seq_ = 0;
  std::vector<FaultOutcome> outcomes_;
};

}  // namespace amdtdc::cli
