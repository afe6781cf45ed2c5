// keystore.hpp's certificate reading and S/MIME signing and verification.
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509_vfy.h>

#include "amdtdc/security/keystore.hpp"
#include "pki.hpp"

namespace amdtdc::security {
namespace {

namespace fs = std::filesystem;
using internal::Deleter;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;

// A read-only memory BIO over `text` (which must outlive it).
BioPtr ReadBio(const std::string& text) {
  BioPtr bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!bio) internal::ThrowOpenSsl("BIO_new_mem_buf");
  return bio;
}

std::string Drain(BIO* bio) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

}  // namespace

CertificateInfo ReadCertificate(const fs::path& pem) {
  const internal::X509Ptr cert = internal::LoadCert(pem);
  return {internal::Rfc2253(X509_get_subject_name(cert.get())),
          internal::Rfc2253(X509_get_issuer_name(cert.get())), internal::NotAfter(cert.get())};
}

std::string SignSmime(const std::string& text, const fs::path& cert, const fs::path& key) {
  const internal::X509Ptr signer = internal::LoadCert(cert);
  const internal::PkeyPtr signer_key = internal::LoadKey(key);
  // The flags of `openssl smime -sign -text`: detached signature over a text/plain MIME part.
  constexpr int kFlags = PKCS7_TEXT | PKCS7_DETACHED;
  BioPtr in = ReadBio(text);
  Pkcs7Ptr p7(PKCS7_sign(signer.get(), signer_key.get(), nullptr, in.get(), kFlags));
  if (!p7) internal::ThrowOpenSsl("cannot sign with " + cert.string());
  // PKCS7_sign consumed `in`; SMIME_write_PKCS7 reads the clear text again for the first part.
  BioPtr again = ReadBio(text);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), again.get(), kFlags) != 1) {
    internal::ThrowOpenSsl("cannot write the S/MIME message");
  }
  return Drain(out.get());
}

std::optional<std::string> VerifySmime(const std::string& smime, const fs::path& ca_cert) {
  const internal::X509Ptr ca = internal::LoadCert(ca_cert);
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    internal::ThrowOpenSsl("cannot build a certificate store");
  }
  BioPtr in = ReadBio(smime);
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content));
  BioPtr content_owner(content);
  BioPtr out(BIO_new(BIO_s_mem()));
  // What Fast DDS 2.9 does with governance and permissions files (Permissions.cpp).
  const bool ok = p7 && content && out &&
                  PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) == 1;
  ERR_clear_error();
  if (!ok) return std::nullopt;
  return Drain(out.get());
}

}  // namespace amdtdc::security
