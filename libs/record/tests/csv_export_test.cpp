#include "amdtdc/record/csv_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "amdtdc/record/record_file.hpp"

namespace amdtdc::record {
namespace {

namespace fs = std::filesystem;
using namespace transport;

fs::path Dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "amdtdc_csv_export_test" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CsvExport, LoopTopicHasAHeaderAndOneRowPerRecordWithExactNumbers) {
  const fs::path dir = Dir("command");
  {
    RecordWriter w(RecordPath(dir, TopicOf<CommandMsg>::kInfo), TopicOf<CommandMsg>::kInfo);
    CommandMsg c;
    c.k = 4;
    c.t_plant_ns = -5;
    c.force_n = 0.1;
    c.mode = 1;
    w.Append(123, c);
    c.force_n = std::nan("");
    c.source = 1;
    w.Append(124, c);
    w.Close();
  }
  const CsvExport e = ExportCsv(dir / "command.amdrec", dir / "csv");
  ASSERT_EQ(e.files.size(), 1u);
  EXPECT_EQ(e.files[0].path, dir / "csv" / "command.csv");
  EXPECT_EQ(e.files[0].rows, 2u);
  EXPECT_EQ(e.warning, "");
  EXPECT_EQ(Text(dir / "csv" / "command.csv"),
            "t_recv_ns,k,t_plant_ns,t_sensor_ns,t_publish_ns,force_n,mode,source\n"
            "123,4,-5,0,0,0.1,1,0\n"
            "124,4,-5,0,0,nan,1,1\n");
  EXPECT_FALSE(fs::exists(dir / "csv" / "command.csv.tmp"));
}

TEST(CsvExport, StatusServicesGoToTheirOwnFileAndStringsAreQuoted) {
  const fs::path dir = Dir("status");
  {
    RecordWriter w(RecordPath(dir, TopicOf<StatusMsg>::kInfo), TopicOf<StatusMsg>::kInfo);
    StatusMsg s;
    s.seq = 7;
    s.mode_reason = "said \"stop\", twice";
    s.alarms = {"a", "b"};
    ServiceHealthMsg h;
    h.service = "plant";
    h.alive = true;
    h.state = ServiceState::kRunning;
    s.services = {h, h};
    s.services[1].service = "sensor";
    w.Append(10, s);
    s.services.clear();
    s.alarms.clear();
    w.Append(11, s);
    w.Close();
  }
  const CsvExport e = ExportCsv(dir / "status.amdrec", dir);
  ASSERT_EQ(e.files.size(), 2u);
  EXPECT_EQ(e.files[0].rows, 2u);
  EXPECT_EQ(e.files[1].rows, 2u);
  const std::string status = Text(dir / "status.csv");
  EXPECT_EQ(status.substr(0, status.find('\n')),
            "t_recv_ns,t_ns,seq,mode,k,t_s,top_accel_mps2,force_n,late_commands,lost_commands,"
            "deadline_missed,latency_p50_us,latency_p99_us,latency_max_us,services,mode_reason,"
            "mode_since_s,alarms");
  EXPECT_NE(status.find("\n10,0,7,0,0,0,0,0,0,0,0,0,0,0,2,\"said \"\"stop\"\", twice\",0,a;b\n"),
            std::string::npos)
      << status;
  EXPECT_NE(status.find("\n11,0,7,0,0,0,0,0,0,0,0,0,0,0,0,\"said \"\"stop\"\", twice\",0,\n"),
            std::string::npos)
      << status;
  EXPECT_EQ(Text(dir / "status_services.csv"),
            "t_recv_ns,status_seq,index,service,pid,state,alive,heartbeat_age_s,k,rejected,"
            "deadline_missed\n"
            "10,7,0,plant,0,2,1,0,0,0,0\n"
            "10,7,1,sensor,0,2,1,0,0,0,0\n");
}

TEST(CsvExport, ErrorsNameTheFile) {
  const fs::path dir = Dir("errors");
  std::ofstream(dir / "bad.amdrec") << "not a recording";
  try {
    ExportCsv(dir / "bad.amdrec", dir);
    FAIL() << "no error";
  } catch (const RecordError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "bad.amdrec").string() +
                                         ": byte 0: not an amdtdc recording (no AMDREC1 magic)");
  }
}

}  // namespace
}  // namespace amdtdc::record
