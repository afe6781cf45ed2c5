#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "amdtdc/config/scenario.hpp"
#include "amdtdc/sim/setup.hpp"
#include "amdtdc/transport/messages.hpp"
#include "commands.hpp"
#include "launch.hpp"
#include "launch_faults.hpp"

namespace amdtdc::cli {

/// What the orchestration of a launch leaves for its results.
struct RunFacts {
  std::filesystem::path dir;  ///< the run's output folder (plant record in dir/plant)
  std::chrono::steady_clock::time_point t_start;
  double startup_s = 0.0;   ///< the services started → every one set up, matched and ready
  double run_wall_s = 0.0;  ///< START to the plant's last step
  std::map<std::string, transport::HeartbeatMsg> last;  ///< every service's last heartbeat
  std::map<std::string, double> peak_rss_mb;
  std::map<std::string, double> cpu_s;  ///< user + system CPU until STOP
};

/// The results of a launch that ran to its end: the plant's record (read by column name,
/// libs/loop/plant_record.hpp) beside the uncontrolled twin computed here, timeseries.csv,
/// psd.csv, figures, summary.json with the loop's and every service's figures and the faults'
/// outcomes, the table on stdout, and the report for the campaign. Returns the exit code.
int WriteLaunchResults(const LaunchOptions& o, const config::Scenario& scenario,
                       const sim::SimSetup& setup, const ProcessGroup& group, RunFacts& facts,
                       FaultRun& fault_run);

}  // namespace amdtdc::cli
