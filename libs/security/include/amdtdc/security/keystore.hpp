#pragma once

// The DDS Security keystore: one certificate authority, and one enclave per identity with what
// Fast DDS 2.9's builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) need, laid out as
// SROS2 lays out its keystores (docs/security.md):
//
//   KEYSTORE/private/ca.key.pem            (0600) the CA's private key
//   KEYSTORE/public/ca.cert.pem            the CA: identity CA and permissions CA at once
//   KEYSTORE/public/governance.xml, .p7s   the governance, S/MIME-signed by the CA
//   KEYSTORE/enclaves/NAME/cert.pem        NAME's certificate (CN=NAME, O=the CA's O)
//   KEYSTORE/enclaves/NAME/key.pem         (0600) its private key
//   KEYSTORE/enclaves/NAME/identity_ca.cert.pem, permissions_ca.cert.pem   copies of the CA
//   KEYSTORE/enclaves/NAME/governance.p7s  copy of the public one
//   KEYSTORE/enclaves/NAME/permissions.xml, .p7s   NAME's permissions, signed by the CA
//
// Keys are ECDSA prime256v1, certificates X.509 v3 signed with SHA-256. An enclave is all a
// service's host needs; the CA key never has to leave the machine that issues.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amdtdc/security/policy.hpp"

namespace amdtdc::security {

/// Files of a keystore, relative to its folder.
inline constexpr const char* kCaKeyFile = "private/ca.key.pem";
inline constexpr const char* kCaCertFile = "public/ca.cert.pem";
inline constexpr const char* kGovernanceXmlFile = "public/governance.xml";
inline constexpr const char* kGovernanceFile = "public/governance.p7s";
inline constexpr const char* kEnclavesDir = "enclaves";

/// Files of an enclave, relative to KEYSTORE/enclaves/NAME.
inline constexpr const char* kEnclaveFiles[] = {
    "cert.pem",       "key.pem",         "identity_ca.cert.pem", "permissions_ca.cert.pem",
    "governance.p7s", "permissions.xml", "permissions.p7s"};

/// Lifetimes of what the keystore issues.
inline constexpr int kCaValidityDays = 3652;       ///< 10 years
inline constexpr int kIdentityValidityDays = 731;  ///< 2 years
/// notBefore (and the permissions' not_before) are set this far before the moment of issue, so
/// that hosts whose clocks run behind (and Fast DDS reading not_before as local time) accept
/// them at once.
inline constexpr std::chrono::hours kBackdate{24};

/// KEYSTORE/enclaves/NAME.
std::filesystem::path EnclaveDir(const std::filesystem::path& keystore, const std::string& name);

/// Creates the keystore's CA in `dir` (created if missing): an ECDSA prime256v1 key in
/// private/ca.key.pem (mode 0600) and a self-signed X.509 v3 certificate in public/ca.cert.pem,
/// subject "CN=amdtdc CA, O=<organization>", valid 10 years, basicConstraints CA:TRUE (critical)
/// and keyUsage keyCertSign, cRLSign, digitalSignature (critical; digitalSignature because the
/// CA also signs the governance and permissions documents).
///
/// `organization`: 1-64 printable ASCII characters, none of , + = " \ < > ; # and no leading or
/// trailing space (Fast DDS 2.9 compares subject names by splitting them at commas).
/// Throws InputError if `dir` already has a CA (either file), saying how to start over, or for
/// a bad organization; std::runtime_error if a file cannot be written or OpenSSL fails.
void InitKeystore(const std::filesystem::path& dir, const std::string& organization = "amdtdc");

/// Issues identity `name` (one GrantFor() accepts): a fresh ECDSA prime256v1 key, a certificate
/// "CN=<name>, O=<the CA's organization>" signed by the CA (keyUsage digitalSignature, critical;
/// CA:FALSE; valid 2 years), its permissions.xml (GrantFor(name)) and permissions.p7s, and
/// copies of the CA certificate and governance.p7s in KEYSTORE/enclaves/NAME. An existing
/// enclave of that name is replaced as a whole (key rotation); the new one is built aside and
/// renamed into place.
///
/// If public/governance.* are missing they are written for `loop` first. If they exist but
/// were written for another protection (or by hand), throws InputError: one keystore has one
/// governance, change it for everyone with IssueAll (`amdtdc keys issue --site`).
/// Throws InputError if the keystore has no CA or `name` is unknown.
void IssueIdentity(const std::filesystem::path& keystore, const std::string& name, Protection loop);

/// (Re)writes public/governance.xml and .p7s for `loop`, then IssueIdentity() for each of
/// `names` in order. All names are checked before anything is written.
void IssueAll(const std::filesystem::path& keystore, const std::vector<std::string>& names,
              Protection loop);

/// The protection public/governance.xml was written for, nullopt if it is missing or is no
/// GovernanceXml() output.
std::optional<Protection> KeystoreProtection(const std::filesystem::path& keystore);

/// The Fast DDS DomainParticipant properties that make a participant identity `name` of the
/// keystore: the three builtin plugins and file:// URIs of the enclave's files (absolute
/// paths), in this order:
///   dds.sec.auth.plugin = builtin.PKI-DH
///   dds.sec.auth.builtin.PKI-DH.identity_ca, .identity_certificate, .private_key
///   dds.sec.access.plugin = builtin.Access-Permissions
///   dds.sec.access.builtin.Access-Permissions.permissions_ca, .governance, .permissions
///   dds.sec.crypto.plugin = builtin.AES-GCM-GMAC
/// Throws InputError naming the first missing file and the `amdtdc keys issue` command that
/// makes it.
std::vector<std::pair<std::string, std::string>> SecurityProperties(
    const std::filesystem::path& keystore, const std::string& name);

// ---- Certificates and signed documents -------------------------------------------------------

/// What a PEM certificate file says about itself.
struct CertificateInfo {
  /// The subject as Fast DDS 2.9 compares it with a permissions grant's subject_name: OpenSSL
  /// RFC 2253 form, most specific first, e.g. "CN=controller,O=amdtdc".
  std::string subject;
  std::string issuer;  ///< same form
  std::chrono::system_clock::time_point not_after;
};

/// Reads a PEM certificate; InputError if it cannot be read.
CertificateInfo ReadCertificate(const std::filesystem::path& pem);

/// `text` signed as `openssl smime -sign -text -signer CERT -inkey KEY` does: a detached S/MIME
/// (multipart/signed) message whose signed part is "Content-Type: text/plain" + `text`, with
/// the signer's certificate included. `cert` and `key` are PEM files.
std::string SignSmime(const std::string& text, const std::filesystem::path& cert,
                      const std::filesystem::path& key);

/// The signed text of an S/MIME message (SignSmime) if its signature verifies and its signer's
/// certificate chains to `ca_cert` (a PEM file) for S/MIME signing, as Fast DDS checks
/// governance and permissions files; nullopt otherwise. Line ends come back as CRLF.
std::optional<std::string> VerifySmime(const std::string& smime,
                                       const std::filesystem::path& ca_cert);

}  // namespace amdtdc::security
