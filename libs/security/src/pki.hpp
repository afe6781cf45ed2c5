#pragma once

// Private to libs/security: owning handles for OpenSSL objects, keys and certificates as the
// keystore needs them, and small file helpers.

#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/x509.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

namespace amdtdc::security::internal {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using PkeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;

/// Throws std::runtime_error "`what`: <OpenSSL's queued errors>" and clears the queue.
[[noreturn]] void ThrowOpenSsl(const std::string& what);

/// A fresh ECDSA key on prime256v1 (P-256).
PkeyPtr GenerateKey();

/// What MakeCertificate puts in a certificate.
struct CertSpec {
  std::string common_name;
  std::string organization;
  int validity_days = 0;
  bool ca =
      false;  ///< CA:TRUE, keyCertSign cRLSign digitalSignature; else CA:FALSE, digitalSignature
};

/// An X.509 v3 certificate for `key` with subject "O=..., CN=..." (RFC 2253: "CN=...,O=..."), a
/// random 159-bit serial, notBefore kBackdate ago, signed with SHA-256 by `issuer_key` under
/// `issuer`'s name, or self-signed when `issuer` is null.
X509Ptr MakeCertificate(const CertSpec& spec, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key);

std::string KeyPem(EVP_PKEY* key);
std::string CertPem(X509* cert);
/// InputError naming the file if it cannot be read or parsed.
PkeyPtr LoadKey(const std::filesystem::path& pem);
X509Ptr LoadCert(const std::filesystem::path& pem);

/// `name` as Fast DDS 2.9 prints it for comparison: X509_NAME_print_ex with
/// XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB.
std::string Rfc2253(const X509_NAME* name);
/// The first entry `nid` of `name` as UTF-8, empty if there is none.
std::string NameEntry(const X509_NAME* name, int nid);
std::chrono::system_clock::time_point NotAfter(const X509* cert);

/// Writes `data` to `path` through a temporary file in the same folder renamed into place; the
/// file has mode `mode` whatever the umask. Throws std::runtime_error naming the file.
void WriteFile(const std::filesystem::path& path, const std::string& data, mode_t mode = 0644);
/// The whole file; InputError naming it if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace amdtdc::security::internal
