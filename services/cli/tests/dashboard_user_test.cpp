// amdtdc dashboard-user, run as a separate process on real files, the password on stdin.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <string>

#include "amdtdc/dashboard/auth.hpp"
#include "test_util.hpp"

namespace {

using namespace amdtdc::testing;
using amdtdc::dashboard::Role;
using amdtdc::dashboard::UsersFile;

class DashboardUser : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TempDir(std::string("dashboard_user_") +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    users_ = dir_ / "users.txt";
  }

  // `amdtdc dashboard-user ARGS` with `password` and a newline on stdin.
  Result Run(const std::string& args, const std::string& password = "") {
    const fs::path stdin_file = dir_ / "stdin.txt";
    std::ofstream(stdin_file) << password << "\n";
    return RunBin("amdtdc", "dashboard-user " + args + " < " + stdin_file.string());
  }

  fs::path dir_;
  fs::path users_;
};

TEST_F(DashboardUser, AddCreatesTheFileWithAVerifiableHash) {
  const Result r = Run("add alice --role operator --users " + users_.string(), "correct horse");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "added alice (operator) to " + users_.string() + "\n");
  struct stat st {};
  ASSERT_EQ(stat(users_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const UsersFile users = UsersFile::Load(users_);
  ASSERT_NE(users.Find("alice"), nullptr);
  EXPECT_EQ(users.Find("alice")->hash.rfind("$argon2id$v=19$m=65536,t=2,p=1$", 0), 0u);
  EXPECT_EQ(users.Verify("alice", "correct horse"), Role::kOperator);
  EXPECT_FALSE(users.Verify("alice", "correct horse\n"));
}

TEST_F(DashboardUser, RefusesADuplicateUnlessReplace) {
  ASSERT_EQ(Run("add alice --role operator --users " + users_.string(), "first-pass").exit_code, 0);
  const Result dup = Run("add alice --role viewer --users " + users_.string(), "second-pass");
  EXPECT_EQ(dup.exit_code, 1);
  EXPECT_EQ(dup.output, "amdtdc: error: user alice is already in " + users_.string() +
                            ": add --replace to set a new password and role\n");
  EXPECT_EQ(UsersFile::Load(users_).Verify("alice", "first-pass"), Role::kOperator);

  const Result replaced =
      Run("add alice --role viewer --replace --users " + users_.string(), "second-pass");
  ASSERT_EQ(replaced.exit_code, 0) << replaced.output;
  EXPECT_EQ(replaced.output, "replaced alice (viewer) in " + users_.string() + "\n");
  const UsersFile users = UsersFile::Load(users_);
  EXPECT_EQ(users.users().size(), 1u);
  EXPECT_EQ(users.Verify("alice", "second-pass"), Role::kViewer);
}

TEST_F(DashboardUser, ListsNamesAndRolesNeverHashes) {
  ASSERT_EQ(Run("add alice --role operator --users " + users_.string(), "alice-pass").exit_code, 0);
  ASSERT_EQ(Run("add bob --role viewer --users " + users_.string(), "bob-password").exit_code, 0);
  const Result r = Run("list --users " + users_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "alice                    operator\nbob                      viewer\n");
}

TEST_F(DashboardUser, RemovesAUser) {
  ASSERT_EQ(Run("add alice --role operator --users " + users_.string(), "alice-pass").exit_code, 0);
  ASSERT_EQ(Run("add bob --role viewer --users " + users_.string(), "bob-password").exit_code, 0);
  const Result r = Run("remove alice --users " + users_.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "removed alice from " + users_.string() + "\n");
  EXPECT_EQ(Run("list --users " + users_.string()).output, "bob                      viewer\n");
  const Result again = Run("remove alice --users " + users_.string());
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(again.output, "amdtdc: error: no user alice in " + users_.string() + "\n");
}

TEST_F(DashboardUser, RefusesABadRole) {
  const Result r = Run("add alice --role admin --users " + users_.string(), "alice-pass");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.output, "amdtdc: error: --role admin: expected operator or viewer\n");
  EXPECT_FALSE(fs::exists(users_));
}

TEST_F(DashboardUser, RefusesAShortOrEmptyPassword) {
  Result r = Run("add alice --role operator --users " + users_.string(), "short");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.output, "amdtdc: error: the password has 5 characters: at least 8 are needed\n");
  r = Run("add alice --role operator --users " + users_.string(), "");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.output,
            "amdtdc: error: no password: give it as one line on stdin (at least 8 "
            "characters)\n");
  EXPECT_FALSE(fs::exists(users_));
}

TEST_F(DashboardUser, RefusesABadName) {
  const Result r = Run("add 'al ice' --role operator --users " + users_.string(), "alice-pass");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.output,
            "amdtdc: error: the user name \"al ice\" has the character \" \": use 1 to "
            "64 characters of A-Z a-z 0-9 . _ -\n");
}

TEST_F(DashboardUser, ListOfAMissingFileIsOneLine) {
  const Result r = Run("list --users " + (dir_ / "none.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: " + (dir_ / "none.txt").string() +
                          ": cannot read the users file: No such file or directory (create it "
                          "with amdtdc dashboard-user add NAME --role ROLE --users " +
                          (dir_ / "none.txt").string() + ")\n");
}

TEST_F(DashboardUser, ABrokenUsersFileIsReportedWithItsLine) {
  std::ofstream(users_) << "# users\nalice operator not-a-hash\n";
  const Result r = Run("add bob --role viewer --users " + users_.string(), "bob-password");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "amdtdc: error: " + users_.string() +
                          ":2: the hash of alice is not an argon2id hash (it must start with "
                          "$argon2id$): delete the line and add the user again with amdtdc "
                          "dashboard-user add alice --role operator\n");
}

}  // namespace
