// amdtdc-recorder under realtime pacing (label `timing`, run alone): over a 60 s run the recorder
// holds every sample the loop services wrote on every loop topic.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "test_util.hpp"

namespace amdtdc::testing {
namespace {

/// The object of `"name": {...}` in index.json.
std::string TopicEntry(const std::string& index, const std::string& name) {
  std::smatch m;
  if (std::regex_search(index, m, std::regex("\"" + name + "\": \\{[^}]*\\}"))) return m[0];
  return {};
}

/// The entry of summary.json's processes[] for one service.
std::string ProcessEntry(const std::string& summary, const std::string& name) {
  std::smatch m;
  if (std::regex_search(summary, m, std::regex("\\{[^{}]*\"name\": \"" + name + "\"[^{}]*\\}"))) {
    return m[0];
  }
  return {};
}

TEST(RecorderRealtime, SixtySecondsRecordEverySampleTheLoopWrote) {
  const fs::path dir = TempDir("recorder_realtime60");
  const Result r = RunBin("amdtdc",
                          "launch --mode realtime --duration 60 --record --no-figures "
                          "--domain " +
                              std::to_string(UniqueDomain(67)) + " --config " + kPreset.string() +
                              " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = ReadAll(dir / "summary.json");
  const std::string index = ReadAll(dir / "recording" / "index.json");
  ASSERT_EQ(JsonNumber(summary, "samples"), 60000.0) << summary;

  // Which service writes each loop topic.
  const std::pair<const char*, const char*> writers[] = {
      {"plant_output", "plant"}, {"measurement", "sensor"}, {"command", "controller"}};
  for (const auto& [topic, service] : writers) {
    const std::string entry = TopicEntry(index, topic);
    ASSERT_FALSE(entry.empty()) << topic << " missing from " << index;
    const std::string process = ProcessEntry(summary, service);
    ASSERT_FALSE(process.empty()) << service << " missing from processes[] of " << summary;
    const double written = JsonNumber(process, "samples_out");
    ASSERT_FALSE(std::isnan(written))
        << "summary.json processes[] has no samples_out for " << service
        << " (amdtdc launch must report each service's final heartbeat counters): " << process;
    EXPECT_EQ(JsonNumber(entry, "samples"), written) << topic << ": " << entry;
    EXPECT_EQ(JsonNumber(entry, "dropped"), 0.0) << topic << ": " << entry;
  }
  // Every step published one plant output, and the recorder saw them all, in one run of k.
  const std::string plant = TopicEntry(index, "plant_output");
  EXPECT_EQ(JsonNumber(plant, "samples"), 60000.0) << plant;
  EXPECT_EQ(JsonNumber(plant, "missing_k"), 0.0) << plant;
}

}  // namespace
}  // namespace amdtdc::testing
