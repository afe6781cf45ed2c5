#include "amdtdc/security/keystore.hpp"

#include <unistd.h>

#include <algorithm>
#include <system_error>

#include "amdtdc/common/error.hpp"
#include "pki.hpp"

namespace amdtdc::security {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::system_clock;

void CreateDirs(const fs::path& dir, fs::perms perms) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError("cannot create the folder " + dir.string() +
                     (ec ? ": " + ec.message() : ": a file of that name exists"));
  }
  fs::permissions(dir, perms, ec);
}

std::optional<std::string> OrganizationError(const std::string& org) {
  if (org.empty() || org.size() > 64) return "must have 1 to 64 characters";
  for (char c : org) {
    if (c < 0x20 || c > 0x7e) return "may only contain printable ASCII characters";
    if (std::string(",+=\"\\<>;#").find(c) != std::string::npos) {
      return std::string("must not contain '") + c + "'";
    }
  }
  if (org.front() == ' ' || org.back() == ' ') return "must not start or end with a space";
  return std::nullopt;
}

void RequireCa(const fs::path& keystore) {
  for (const char* file : {kCaCertFile, kCaKeyFile}) {
    if (!fs::exists(keystore / file)) {
      throw InputError(keystore.string() + " has no CA (" + (keystore / file).string() +
                       " is missing): create it with `amdtdc keys init " + keystore.string() + "`");
    }
  }
}

std::string IssueCommand(const fs::path& keystore, const std::string& name) {
  return "`amdtdc keys issue " + keystore.string() + " --identity " + name + "`";
}

// Writes public/governance.{xml,p7s} for `loop`, signed by the keystore's CA.
void WriteGovernance(const fs::path& keystore, Protection loop) {
  const std::string xml = GovernanceXml(loop);
  internal::WriteFile(keystore / kGovernanceXmlFile, xml);
  internal::WriteFile(keystore / kGovernanceFile,
                      SignSmime(xml, keystore / kCaCertFile, keystore / kCaKeyFile));
}

// The keystore's governance, written if missing, re-signed if its signature is not the
// current CA's (a CA made anew); refused if it is another protection's.
void EnsureGovernance(const fs::path& keystore, Protection loop) {
  const fs::path xml_file = keystore / kGovernanceXmlFile;
  const fs::path p7s_file = keystore / kGovernanceFile;
  if (!fs::exists(xml_file) || !fs::exists(p7s_file)) return WriteGovernance(keystore, loop);
  if (internal::ReadFile(xml_file) != GovernanceXml(loop)) {
    const std::optional<Protection> current = KeystoreProtection(keystore);
    throw InputError(
        xml_file.string() + " is " +
        (current ? std::string("the governance for --protection ") + ProtectionName(*current)
                 : std::string("no governance amdtdc wrote")) +
        ", not for --protection " + ProtectionName(loop) +
        ": one keystore has one governance; to change it, re-issue every identity with "
        "`amdtdc keys issue " +
        keystore.string() + " --site SITE.yaml --protection " + ProtectionName(loop) + "`");
  }
  if (!VerifySmime(internal::ReadFile(p7s_file), keystore / kCaCertFile)) {
    WriteGovernance(keystore, loop);
  }
}

void ReplaceDir(const fs::path& fresh, const fs::path& target) {
  const fs::path old = target.parent_path() /
                       ("." + target.filename().string() + ".old-" + std::to_string(getpid()));
  fs::remove_all(old);
  if (fs::exists(target)) fs::rename(target, old);
  fs::rename(fresh, target);
  fs::remove_all(old);
}

void WriteEnclave(const fs::path& keystore, const std::string& name, const Grant& grant,
                  const fs::path& dir) {
  const fs::path ca_cert_file = keystore / kCaCertFile;
  const internal::X509Ptr ca = internal::LoadCert(ca_cert_file);
  const internal::PkeyPtr ca_key = internal::LoadKey(keystore / kCaKeyFile);
  const std::string organization =
      internal::NameEntry(X509_get_subject_name(ca.get()), NID_organizationName);

  const internal::PkeyPtr key = internal::GenerateKey();
  const internal::X509Ptr cert = internal::MakeCertificate(
      {name, organization, kIdentityValidityDays, false}, key.get(), ca.get(), ca_key.get());
  const std::string ca_pem = internal::ReadFile(ca_cert_file);

  internal::WriteFile(dir / "key.pem", internal::KeyPem(key.get()), 0600);
  internal::WriteFile(dir / "cert.pem", internal::CertPem(cert.get()));
  internal::WriteFile(dir / "identity_ca.cert.pem", ca_pem);
  internal::WriteFile(dir / "permissions_ca.cert.pem", ca_pem);
  internal::WriteFile(dir / "governance.p7s", internal::ReadFile(keystore / kGovernanceFile));

  // The subject exactly as Fast DDS will print it from this certificate.
  const std::string subject = internal::Rfc2253(X509_get_subject_name(cert.get()));
  const Validity validity{Clock::now() - kBackdate, internal::NotAfter(cert.get())};
  const std::string permissions = PermissionsXml(name, subject, grant, validity);
  internal::WriteFile(dir / "permissions.xml", permissions);
  internal::WriteFile(dir / "permissions.p7s",
                      SignSmime(permissions, ca_cert_file, keystore / kCaKeyFile));
}

}  // namespace

fs::path EnclaveDir(const fs::path& keystore, const std::string& name) {
  return keystore / kEnclavesDir / name;
}

void InitKeystore(const fs::path& dir, const std::string& organization) {
  if (auto error = OrganizationError(organization)) {
    throw InputError("organization '" + organization + "' " + *error);
  }
  for (const char* file : {kCaCertFile, kCaKeyFile}) {
    if (fs::exists(dir / file)) {
      throw InputError(
          dir.string() + " already has a CA (" + (dir / file).string() +
          "): a new CA would invalidate every identity issued from it. To start over, remove " +
          (dir / "private").string() + " and " + (dir / "public").string() +
          " (or the whole keystore), "
          "run `amdtdc keys init " +
          dir.string() + "` again and re-issue every identity");
    }
  }
  CreateDirs(dir / "private", fs::perms::owner_all);
  CreateDirs(dir / "public", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                 fs::perms::others_read | fs::perms::others_exec);
  const internal::PkeyPtr key = internal::GenerateKey();
  const internal::X509Ptr cert = internal::MakeCertificate(
      {"amdtdc CA", organization, kCaValidityDays, true}, key.get(), nullptr, nullptr);
  internal::WriteFile(dir / kCaKeyFile, internal::KeyPem(key.get()), 0600);
  internal::WriteFile(dir / kCaCertFile, internal::CertPem(cert.get()));
}

std::optional<Protection> KeystoreProtection(const fs::path& keystore) {
  const fs::path file = keystore / kGovernanceXmlFile;
  if (!fs::exists(file)) return std::nullopt;
  const std::string xml = internal::ReadFile(file);
  for (Protection p : {Protection::kEncrypt, Protection::kSign}) {
    if (xml == GovernanceXml(p)) return p;
  }
  return std::nullopt;
}

void IssueIdentity(const fs::path& keystore, const std::string& name, Protection loop) {
  RequireCa(keystore);
  const Grant grant = GrantFor(name);
  EnsureGovernance(keystore, loop);
  const fs::path target = EnclaveDir(keystore, name);
  CreateDirs(target.parent_path(), fs::perms::owner_all | fs::perms::group_read |
                                       fs::perms::group_exec | fs::perms::others_read |
                                       fs::perms::others_exec);
  const fs::path fresh = target.parent_path() / ("." + name + ".new-" + std::to_string(getpid()));
  fs::remove_all(fresh);
  CreateDirs(fresh, fs::perms::owner_all);
  try {
    WriteEnclave(keystore, name, grant, fresh);
    ReplaceDir(fresh, target);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(fresh, ec);
    throw;
  }
}

void IssueAll(const fs::path& keystore, const std::vector<std::string>& names, Protection loop) {
  RequireCa(keystore);
  std::vector<std::string> unique;
  for (const std::string& name : names) {
    GrantFor(name);
    if (std::find(unique.begin(), unique.end(), name) == unique.end()) unique.push_back(name);
  }
  WriteGovernance(keystore, loop);
  for (const std::string& name : unique) IssueIdentity(keystore, name, loop);
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const fs::path& keystore,
                                                                    const std::string& name) {
  if (auto error = IdentityNameError(name)) throw InputError(*error);
  const fs::path enclave = fs::absolute(EnclaveDir(keystore, name)).lexically_normal();
  if (!fs::is_directory(enclave)) {
    throw InputError("no enclave for identity " + name + " in keystore " + keystore.string() +
                     " (" + enclave.string() + "): issue it with " + IssueCommand(keystore, name));
  }
  auto uri = [&](const char* file) {
    const fs::path path = enclave / file;
    if (!fs::is_regular_file(path)) {
      throw InputError(path.string() + " is missing: issue identity " + name + " again with " +
                       IssueCommand(keystore, name));
    }
    return "file://" + path.string();
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", uri("identity_ca.cert.pem")},
      {auth + "identity_certificate", uri("cert.pem")},
      {auth + "private_key", uri("key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", uri("permissions_ca.cert.pem")},
      {access + "governance", uri("governance.p7s")},
      {access + "permissions", uri("permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace amdtdc::security
