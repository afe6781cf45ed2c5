#include "amdtdc/site/site.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>

#include "amdtdc/common/error.hpp"

namespace amdtdc::site {
namespace {

namespace fs = std::filesystem;

const char* const kThreeHosts = R"(domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind]}
  control: {address: 10.77.0.2, services: [sensor, controller]}
  office:  {address: 10.77.0.3, services: [supervisor, dashboard, recorder]}
security: {keystore: keys}
)";

class SiteTest : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("amdtdc-site-test-" + std::to_string(getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& text) {
    const fs::path p = dir_ / "site.yaml";
    std::ofstream(p) << text;
    return p;
  }
  /// The message LoadSite throws for `text`, or "" if it accepts it.
  std::string ErrorOf(const std::string& text) {
    try {
      LoadSite(Write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(SiteTest, ReadsTheExampleSite) {
  const Site s = LoadSite(Write(kThreeHosts));
  EXPECT_EQ(s.domain, 12);
  ASSERT_EQ(s.hosts.size(), 3u);
  EXPECT_EQ(s.hosts[0].name, "roof");
  EXPECT_EQ(s.hosts[1].address, "10.77.0.2");
  EXPECT_EQ(s.hosts[2].line, 5);
  EXPECT_EQ(s.HostOf("controller")->name, "control");
  EXPECT_EQ(s.Coordinator().name, "office");
  EXPECT_EQ(s.HostOf("controller-standby"), nullptr);
  EXPECT_EQ(s.Services(), (std::vector<std::string>{"plant", "wind", "sensor", "controller",
                                                    "supervisor", "dashboard", "recorder"}));
  EXPECT_EQ(s.Addresses(), (std::vector<std::string>{"10.77.0.1", "10.77.0.2", "10.77.0.3"}));
  EXPECT_EQ(s.keystore, dir_ / "keys");
  EXPECT_EQ(s.dashboard_port, 8080);
}

TEST_F(SiteTest, SecurityIsOptional) {
  const Site s = LoadSite(Write(R"(domain: 3
hosts:
  a: {address: 10.0.0.1, services: [plant, wind, sensor, controller, supervisor]}
)"));
  EXPECT_TRUE(s.keystore.empty());
}

TEST_F(SiteTest, ErrorsNameTheLineAndTheFix) {
  std::string e = ErrorOf(R"(domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind]}
  control: {address: 10.77.0.2, services: [sensor, controler]}
  office:  {address: 10.77.0.3, services: [supervisor]}
)");
  EXPECT_NE(e.find("site.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown service 'controler'"), std::string::npos) << e;

  e = ErrorOf(R"(domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind]}
  office:  {address: 10.77.0.3, services: [supervisor, sensor]}
)");
  EXPECT_NE(e.find("service 'controller' is on no host"), std::string::npos) << e;

  e = ErrorOf(R"(domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind, controller]}
  office:  {address: 10.77.0.3, services: [supervisor, sensor, controller]}
)");
  EXPECT_NE(e.find("site.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("'controller' is on two hosts, roof and office"), std::string::npos) << e;

  e = ErrorOf(R"(domain: 12
hosts:
  roof:    {address: 10.77.0.300, services: [plant, wind, sensor, controller, supervisor]}
)");
  EXPECT_NE(e.find("site.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("is not an IPv4 address"), std::string::npos) << e;

  e = ErrorOf(R"(domain: 12
hosts:
  roof:    {address: 10.77.0.1, services: [plant, wind, sensor]}
  office:  {address: 10.77.0.1, services: [supervisor, controller]}
)");
  EXPECT_NE(e.find("is also roof's"), std::string::npos) << e;

  e = ErrorOf("domain: 300\nhosts:\n  a: {address: 10.0.0.1, services: [plant]}\n");
  EXPECT_NE(e.find("site.yaml:1: domain = 300 must be 0..232"), std::string::npos) << e;

  e = ErrorOf("domian: 3\n");
  EXPECT_NE(e.find("unknown key 'domian'"), std::string::npos) << e;

  e = ErrorOf(R"(domain: 1
hosts:
  a: {address: 10.0.0.1, services: [plant, wind, sensor, controller, supervisor], cpu: 2}
)");
  EXPECT_NE(e.find("unknown key 'cpu' in hosts.a"), std::string::npos) << e;

  e = ErrorOf("domain: 1\nhosts:\n  a: {address: 10.0.0.1, services: []}\n");
  EXPECT_NE(e.find("hosts.a.services: expected a non-empty list"), std::string::npos) << e;

  e = ErrorOf("domain: 1\nhosts: [a, b\n");
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
}

TEST_F(SiteTest, UnknownHostListsTheHosts) {
  const Site s = LoadSite(Write(kThreeHosts));
  try {
    RequireHost(s, "basement");
    FAIL() << "accepted an unknown host";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("roof (10.77.0.1), control (10.77.0.2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(RequireHost(s, "control").address, "10.77.0.2");
}

TEST_F(SiteTest, LocalAddressCheck) {
  const std::vector<std::string> mine = LocalAddresses();
  ASSERT_NE(std::find(mine.begin(), mine.end(), "127.0.0.1"), mine.end());
  Site s = LoadSite(Write(R"(domain: 3
hosts:
  here:  {address: 127.0.0.1, services: [plant, wind, sensor, controller]}
  there: {address: 192.0.2.77, services: [supervisor]}
)"));
  EXPECT_NO_THROW(RequireLocalAddress(s, s.hosts[0]));
  try {
    RequireLocalAddress(s, s.hosts[1]);
    FAIL() << "accepted an address this machine does not have";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("site.yaml:4: host there has address 192.0.2.77, but this machine has only"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("127.0.0.1"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace amdtdc::site
