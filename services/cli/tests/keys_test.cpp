// amdtdc keys, run as a separate process on real files.
#include <gtest/gtest.h>

#include <string>

#include "amdtdc/security/keystore.hpp"
#include "test_util.hpp"

namespace {

using namespace amdtdc::testing;
namespace security = amdtdc::security;

const fs::path kSite = fs::path(AMDTDC_SOURCE_DIR) / "deploy/sites/three-hosts.yaml";

class KeysCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir(std::string("keys_") +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    keys_ = dir_ / "keys";
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result Keys(const std::string& args) { return RunBin("amdtdc", "keys " + args); }

  fs::path dir_;
  fs::path keys_;
};

TEST_F(KeysCli, InitThenIssueASiteMakesEveryEnclave) {
  const Result init = Keys("init " + keys_.string() + " --org 'Tower Co'");
  ASSERT_EQ(init.exit_code, 0) << init.output;
  EXPECT_EQ(init.output.rfind("created the CA of keystore " + keys_.string() + "\n", 0), 0u)
      << init.output;
  EXPECT_NE(init.output.find("CN=amdtdc CA,O=Tower Co, valid until "), std::string::npos);

  const Result issue = Keys("issue " + keys_.string() + " --site " + kSite.string());
  ASSERT_EQ(issue.exit_code, 0) << issue.output;
  // The site's seven services, a launcher for each of its three hosts, and ctl: one line each.
  int lines = 0;
  for (char c : issue.output) lines += c == '\n';
  EXPECT_EQ(lines, 11) << issue.output;
  for (const char* name :
       {"plant", "wind", "sensor", "controller", "supervisor", "dashboard", "recorder",
        "launcher-roof", "launcher-control", "launcher-office", "ctl"}) {
    const fs::path enclave = security::EnclaveDir(keys_, name);
    EXPECT_NE(issue.output.find("issued " + std::string(name) + " "), std::string::npos) << name;
    EXPECT_EQ(security::SecurityProperties(keys_, name).size(), 9u) << name;
    EXPECT_EQ(security::ReadCertificate(enclave / "cert.pem").subject,
              "CN=" + std::string(name) + ",O=Tower Co");
  }
  // The measured default (docs/security.md): signed loop topics.
  EXPECT_EQ(security::KeystoreProtection(keys_), security::Protection::kSign);
}

TEST_F(KeysCli, IssueOneIdentityWithEncryptedLoopTopics) {
  ASSERT_EQ(Keys("init " + keys_.string()).exit_code, 0);
  const Result r = Keys("issue " + keys_.string() + " --identity sensor --protection encrypt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("issued sensor ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("(CN=sensor,O=amdtdc, valid until "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("; loop topics encrypt)\n"), std::string::npos) << r.output;
  // Without --protection, the keystore's own is kept (not the default, sign).
  const Result again = Keys("issue " + keys_.string() + " --identity plant");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("; loop topics encrypt)\n"), std::string::npos) << again.output;
}

TEST_F(KeysCli, InitTwiceFailsWithOneLine) {
  ASSERT_EQ(Keys("init " + keys_.string()).exit_code, 0);
  const Result r = Keys("init " + keys_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("amdtdc: error: " + keys_.string() + " already has a CA (", 0), 0u)
      << r.output;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
}

TEST_F(KeysCli, IssueErrorsNameTheFix) {
  Result r = Keys("issue " + keys_.string() + " --identity sensor");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: " + keys_.string() + " has no CA (" +
                          (keys_ / "public/ca.cert.pem").string() +
                          " is missing): create it with `amdtdc keys init " + keys_.string() +
                          "`\n");
  ASSERT_EQ(Keys("init " + keys_.string()).exit_code, 0);
  r = Keys("issue " + keys_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output,
            "amdtdc: error: keys issue: give either --site SITE.yaml (every identity of the site) "
            "or --identity NAME (repeatable)\n");
  r = Keys("issue " + keys_.string() + " --identity sensor --identity actuator");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.rfind("amdtdc: error: unknown identity 'actuator': expected one of ", 0), 0u)
      << r.output;
  EXPECT_FALSE(fs::exists(security::EnclaveDir(keys_, "sensor")));
}

}  // namespace
