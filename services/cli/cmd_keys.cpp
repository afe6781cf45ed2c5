// amdtdc keys init|issue: the DDS Security keystore (libs/security, docs/security.md).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "amdtdc/common/error.hpp"
#include "amdtdc/security/keystore.hpp"
#include "amdtdc/security/policy.hpp"
#include "amdtdc/site/site.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;

std::string Date(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
  return buf;
}

int Init(const KeysOptions& o) {
  const fs::path dir = o.dir;
  security::InitKeystore(dir, o.org);
  const security::CertificateInfo ca = security::ReadCertificate(dir / security::kCaCertFile);
  std::printf("created the CA of keystore %s\n", dir.c_str());
  std::printf("  %-40s its private key (mode 0600): keep it on this machine only\n",
              (dir / security::kCaKeyFile).c_str());
  std::printf("  %-40s %s, valid until %s\n", (dir / security::kCaCertFile).c_str(),
              ca.subject.c_str(), Date(ca.not_after).c_str());
  std::printf("next: amdtdc keys issue %s --site SITE.yaml\n", dir.c_str());
  return 0;
}

// Every identity a site needs: its services, one launcher per host, the operators' ctl.
std::vector<std::string> SiteIdentities(const site::Site& s) {
  std::vector<std::string> names = s.Services();
  for (const site::Host& h : s.hosts) names.push_back(security::LauncherIdentity(h.name));
  names.push_back("ctl");
  return names;
}

security::Protection ChosenProtection(const KeysOptions& o) {
  if (o.protection.empty()) {
    return security::KeystoreProtection(o.dir).value_or(security::Protection::kSign);
  }
  const std::optional<security::Protection> p = security::ParseProtection(o.protection);
  if (!p) throw InputError("--protection " + o.protection + ": expected encrypt or sign");
  return *p;
}

int Issue(const KeysOptions& o) {
  if (o.site.empty() == o.identities.empty()) {
    throw InputError(
        "keys issue: give either --site SITE.yaml (every identity of the site) or "
        "--identity NAME (repeatable)");
  }
  const fs::path dir = o.dir;
  const security::Protection protection = ChosenProtection(o);
  std::vector<std::string> names;
  if (!o.site.empty()) {
    const site::Site s = site::LoadSite(o.site);
    names = SiteIdentities(s);
    std::error_code ec;
    if (!s.keystore.empty() &&
        fs::weakly_canonical(dir, ec) != fs::weakly_canonical(s.keystore, ec)) {
      std::fprintf(stderr, "amdtdc: note: %s names keystore %s, not %s\n", o.site.c_str(),
                   s.keystore.c_str(), dir.c_str());
    }
    security::IssueAll(dir, names, protection);
  } else {
    names = o.identities;
    for (const std::string& name : names) security::GrantFor(name);
    for (const std::string& name : names) security::IssueIdentity(dir, name, protection);
  }
  for (const std::string& name : names) {
    const fs::path enclave = security::EnclaveDir(dir, name);
    const security::CertificateInfo cert = security::ReadCertificate(enclave / "cert.pem");
    std::printf("issued %-20s %s (%s, valid until %s; loop topics %s)\n", name.c_str(),
                enclave.c_str(), cert.subject.c_str(), Date(cert.not_after).c_str(),
                security::ProtectionName(protection));
  }
  return 0;
}

}  // namespace

int Keys(const KeysOptions& o) {
  if (o.action == "init") return Init(o);
  if (o.action == "issue") return Issue(o);
  throw InputError("keys " + o.action + ": expected init or issue");
}

}  // namespace amdtdc::cli
