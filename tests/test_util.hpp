// Helpers for tests that run amdtdc executables as separate processes.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace amdtdc::testing {

namespace fs = std::filesystem;

inline const fs::path kPreset = fs::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios/paper-5dof.yaml";
inline const fs::path kBin = fs::path(AMDTDC_BIN_DIR);

struct Result {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};

/// Runs `exe args` (exe relative to build/bin) and captures its output.
inline Result RunBin(const std::string& exe, const std::string& args) {
  const std::string cmd = (kBin / exe).string() + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline fs::path TempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / "amdtdc_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

inline std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The number after `"key": ` in a JSON text (the first occurrence), NaN if absent.
inline double JsonNumber(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": (-?[0-9.eE+-]+)"))) {
    return std::stod(m[1]);
  }
  return std::nan("");
}

/// A DDS domain id no other test process holds, so that tests run in parallel never see each
/// other's services: each call takes a domain by an exclusive lock on a file in /tmp, held
/// until this process ends. `offset` only spreads the starting point.
inline int UniqueDomain(int offset) {
  const int start = (static_cast<int>(getpid()) * 13 + offset * 37) % 200;
  for (int i = 0; i < 200; ++i) {
    const int domain = 20 + (start + i) % 200;
    const std::string lock = "/tmp/amdtdc-test-domain-" + std::to_string(domain) + ".lock";
    const int fd = open(lock.c_str(), O_CREAT | O_RDWR, 0666);
    if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // fd stays open: held
    if (fd >= 0) close(fd);
  }
  return 10;
}

}  // namespace amdtdc::testing
