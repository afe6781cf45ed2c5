#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amdtdc/config/scenario.hpp"
#include "amdtdc/sim/simulator.hpp"

namespace amdtdc::cli {

/// Options shared by the commands that run a scenario.
struct ScenarioOptions {
  std::string config;
  std::vector<std::string> sets;
  bool allow_unstable = false;
};

struct SimulateOptions {
  ScenarioOptions scenario;
  std::string out;
  bool figures = true;
};

struct SweepOptions {
  ScenarioOptions scenario;
  std::string ratios;      ///< "0.51,1,5"
  std::string ratios_log;  ///< "0.51:8000:30"
  std::string out;
  int threads = 0;
};

struct ReproduceOptions {
  std::string config;  ///< empty: the paper preset
  std::string out;
  int threads = 0;
};

struct WindOptions {
  ScenarioOptions scenario;
  std::string out;
};

struct FitOptions {
  std::string config;
  std::string masses_kg;
  std::string freqs_hz;
};

struct LaunchOptions {
  ScenarioOptions scenario;
  std::string mode = "realtime";
  double duration_s = 60.0;
  std::string out;
  int domain = 0;
  double discovery_timeout_s = 20.0;
  bool figures = true;
  std::vector<std::string> external;  ///< services started elsewhere (another host)
};

int Simulate(const SimulateOptions& o);
/// Starts the five services as processes, runs them, writes the results (cmd_launch.cpp).
int Launch(const LaunchOptions& o);
int Sweep(const SweepOptions& o);
int ReproducePaper(const ReproduceOptions& o);
int ExportWind(const WindOptions& o);
int FitBuilding(const FitOptions& o);

// Helpers shared by the commands (common.cpp).

/// Loads the scenario with its --set overrides; throws InputError.
config::Scenario LoadScenario(const ScenarioOptions& o);
/// The paper preset, deploy/scenarios/paper-5dof.yaml, found next to the build or the source.
std::filesystem::path PaperPreset();
/// Creates DIR (and parents); throws InputError if it exists and is not a folder.
void PrepareOutDir(const std::filesystem::path& dir);
/// Parses "a,b,c" into numbers; throws InputError naming the option.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);

/// Runs a scenario pair with recording and writes summary.json, timeseries.csv, psd.csv
/// (and figures when asked) into dir. Returns the result.
sim::PairResult RunAndWrite(const sim::SimSetup& setup, const config::Scenario& scenario,
                            const std::filesystem::path& dir, bool figures,
                            const std::string& title);

/// One printed line of a result pair.
void PrintPair(const std::string& label, const sim::SimSetup& setup, const sim::PairResult& r);

}  // namespace amdtdc::cli
