#include "amdtdc/site/install.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>

#include "amdtdc/common/error.hpp"

namespace amdtdc::site {
namespace {

namespace fs = std::filesystem;

/// A unit file read as systemd reads it: section -> key -> values (a key may repeat).
using Unit = std::map<std::string, std::multimap<std::string, std::string>>;

Unit Parse(const std::string& text) {
  Unit u;
  std::istringstream in(text);
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.front() == '[') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const auto eq = line.find('=');
    EXPECT_NE(eq, std::string::npos) << line;
    u[section].emplace(line.substr(0, eq), line.substr(eq + 1));
  }
  return u;
}

std::string One(const Unit& u, const std::string& section, const std::string& key) {
  const auto s = u.find(section);
  if (s == u.end()) return "<no section " + section + ">";
  const auto [a, b] = s->second.equal_range(key);
  if (a == b) return "<no " + key + ">";
  EXPECT_EQ(std::distance(a, b), 1) << key;
  return a->second;
}

class InstallTest : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("amdtdc-install-test-" + std::to_string(getpid()));
  Site site_;
  void SetUp() override {
    fs::create_directories(dir_);
    std::ofstream(dir_ / "site.yaml") << "domain: 12\nhosts:\n"
        "  roof:    {address: 10.77.0.1, services: [plant, wind]}\n"
        "  control: {address: 10.77.0.2, services: [sensor, controller]}\n"
        "  office:  {address: 10.77.0.3, services: [supervisor, dashboard, recorder, "
        "controller-standby]}\n"
        "security: {keystore: ../keys}\n";
    site_ = LoadSite(dir_ / "site.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::map<std::string, std::string> Files(const std::string& host, InstallOptions o = {}) {
    o.prefix = "/srv/stage";
    if (o.bin_dir.empty()) o.bin_dir = "/opt/amdtdc/bin";
    std::map<std::string, std::string> out;
    for (const InstallFile& f : InstallFiles(site_, RequireHost(site_, host), o)) {
      out[f.path.string()] = f.text;
    }
    return out;
  }
};

TEST_F(InstallTest, AUnitPerServiceAndATarget) {
  const auto f = Files("roof");
  std::vector<std::string> names;
  for (const auto& [p, t] : f) names.push_back(p);
  EXPECT_EQ(names, (std::vector<std::string>{"/srv/stage/etc/amdtdc/amdtdc.env",
                                             "/srv/stage/etc/systemd/system/amdtdc-plant.service",
                                             "/srv/stage/etc/systemd/system/amdtdc-wind.service",
                                             "/srv/stage/etc/systemd/system/amdtdc.target"}));
  const Unit target = Parse(f.at("/srv/stage/etc/systemd/system/amdtdc.target"));
  EXPECT_EQ(One(target, "Unit", "Wants"), "amdtdc-plant.service amdtdc-wind.service");
  EXPECT_EQ(One(target, "Install", "WantedBy"), "multi-user.target");
  EXPECT_EQ(f.at("/srv/stage/etc/amdtdc/amdtdc.env").substr(
                f.at("/srv/stage/etc/amdtdc/amdtdc.env").find("AMDTDC_QOS_FILE")),
            "AMDTDC_QOS_FILE=/srv/stage/etc/amdtdc/amdtdc_qos.xml\n");
}

TEST_F(InstallTest, LoopServiceUnitIsNotifyWithWatchdogFifoAndLimits) {
  const Unit u = Parse(Files("roof").at("/srv/stage/etc/systemd/system/amdtdc-plant.service"));
  EXPECT_EQ(One(u, "Service", "Type"), "notify");
  EXPECT_EQ(One(u, "Service", "NotifyAccess"), "main");
  EXPECT_EQ(One(u, "Service", "WatchdogSec"), "2");
  EXPECT_EQ(One(u, "Service", "Restart"), "on-failure");
  EXPECT_EQ(One(u, "Service", "CPUSchedulingPolicy"), "fifo");
  EXPECT_EQ(One(u, "Service", "CPUSchedulingPriority"), "60");
  EXPECT_EQ(One(u, "Service", "LimitRTPRIO"), "99");
  EXPECT_EQ(One(u, "Service", "LimitMEMLOCK"), "infinity");
  EXPECT_EQ(One(u, "Service", "EnvironmentFile"), "/srv/stage/etc/amdtdc/amdtdc.env");
  EXPECT_EQ(One(u, "Service", "ExecStart"),
            "/opt/amdtdc/bin/amdtdc-plant --config /srv/stage/etc/amdtdc/scenario.yaml --site "
            "/srv/stage/etc/amdtdc/site.yaml --host roof --forever --armed");
  EXPECT_EQ(One(u, "Unit", "PartOf"), "amdtdc.target");
  EXPECT_EQ(One(u, "Install", "WantedBy"), "amdtdc.target");
}

TEST_F(InstallTest, CoordinatorOnTheSupervisorsHostOnly) {
  const auto office = Files("office");
  const std::string coord = "/srv/stage/etc/systemd/system/amdtdc-coordinator.service";
  ASSERT_EQ(office.count(coord), 1u);
  EXPECT_EQ(Files("control").count("/srv/stage/etc/systemd/system/amdtdc-coordinator.service"),
            0u);
  const Unit u = Parse(office.at(coord));
  EXPECT_EQ(One(u, "Service", "Type"), "notify");
  EXPECT_EQ(One(u, "Service", "ExecStart"),
            "/opt/amdtdc/bin/amdtdc site run /srv/stage/etc/amdtdc/site.yaml --host office");
  EXPECT_EQ(One(u, "Service", "TimeoutStartSec"), "infinity");
  InstallOptions no_arm;
  no_arm.arm = false;
  EXPECT_EQ(One(Parse(Files("office", no_arm).at(coord)), "Service", "ExecStart"),
            "/opt/amdtdc/bin/amdtdc site run /srv/stage/etc/amdtdc/site.yaml --host office "
            "--no-arm");
  const Unit target = Parse(office.at("/srv/stage/etc/systemd/system/amdtdc.target"));
  EXPECT_EQ(One(target, "Unit", "Wants"),
            "amdtdc-supervisor.service amdtdc-dashboard.service amdtdc-recorder.service "
            "amdtdc-controller-standby.service amdtdc-coordinator.service");
}

TEST_F(InstallTest, OtherServicesArguments) {
  InstallOptions o;
  o.dashboard_users = true;
  const auto f = Files("office", o);
  const auto exec = [&](const std::string& s) {
    return One(Parse(f.at("/srv/stage/etc/systemd/system/amdtdc-" + s + ".service")), "Service",
               "ExecStart");
  };
  EXPECT_EQ(exec("dashboard"),
            "/opt/amdtdc/bin/amdtdc-dashboard --site /srv/stage/etc/amdtdc/site.yaml --host "
            "office --listen 10.77.0.3:8080 --users /srv/stage/etc/amdtdc/dashboard-users");
  EXPECT_EQ(exec("controller-standby"),
            "/opt/amdtdc/bin/amdtdc-controller --config /srv/stage/etc/amdtdc/scenario.yaml "
            "--site /srv/stage/etc/amdtdc/site.yaml --host office --forever --role standby");
  EXPECT_NE(exec("recorder").find("--out /srv/stage/var/lib/amdtdc/recording"), std::string::npos);
  // Not loop services: normal scheduling.
  const Unit dash = Parse(f.at("/srv/stage/etc/systemd/system/amdtdc-dashboard.service"));
  EXPECT_EQ(dash.at("Service").count("CPUSchedulingPolicy"), 0u);
  // The recorder keeps its last recording when it restarts (%% is systemd's literal %).
  const Unit rec = Parse(f.at("/srv/stage/etc/systemd/system/amdtdc-recorder.service"));
  EXPECT_EQ(rec.at("Service").count("ExecStartPre"), 2u);
  EXPECT_NE(f.at("/srv/stage/etc/systemd/system/amdtdc-recorder.service").find("%%Y%%m%%d"),
            std::string::npos);
}

TEST_F(InstallTest, PathsWithSpacesAndPercentAreQuotedAndEscaped) {
  InstallOptions o;
  o.bin_dir = "/opt/amdtdc 100%/bin";
  const Unit u = Parse(Files("control", o).at("/srv/stage/etc/systemd/system/amdtdc-sensor.service"));
  EXPECT_EQ(One(u, "Service", "ExecStart").substr(0, 39), "\"/opt/amdtdc 100%%/bin/amdtdc-sensor\" -");
}

TEST_F(InstallTest, BadOptionsNameTheFix) {
  InstallOptions o;
  o.bin_dir = "relative/bin";
  o.prefix = "/srv";
  try {
    InstallFiles(site_, RequireHost(site_, "roof"), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--bin relative/bin: give the absolute folder of the amdtdc executables");
  }
  o.bin_dir = "/bin";
  o.watchdog_s = 0;
  EXPECT_THROW(InstallFiles(site_, RequireHost(site_, "roof"), o), InputError);
  o.watchdog_s = 2;
  o.prefix = "stage";
  EXPECT_THROW(InstallFiles(site_, RequireHost(site_, "roof"), o), InputError);
}

TEST_F(InstallTest, InstalledSiteReadsBackTheSameWithTheKeystoreBesideIt) {
  fs::create_directories(dir_ / "installed");
  std::ofstream(dir_ / "installed/site.yaml") << InstalledSiteYaml(site_);
  const Site again = LoadSite(dir_ / "installed/site.yaml");
  EXPECT_EQ(again.domain, 12);
  EXPECT_EQ(again.keystore, fs::weakly_canonical(dir_ / "installed/keys"));
  ASSERT_EQ(again.hosts.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(again.hosts[i].name, site_.hosts[i].name);
    EXPECT_EQ(again.hosts[i].address, site_.hosts[i].address);
    EXPECT_EQ(again.hosts[i].services, site_.hosts[i].services);
  }
}

TEST_F(InstallTest, HostIdentities) {
  EXPECT_EQ(HostIdentities(site_, RequireHost(site_, "roof")),
            (std::vector<std::string>{"plant", "wind", "launcher-roof"}));
  EXPECT_EQ(HostIdentities(site_, RequireHost(site_, "office")).back(), "ctl");
}

}  // namespace
}  // namespace amdtdc::site
