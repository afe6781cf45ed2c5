#include "amdtdc/security/keystore.hpp"

#include <gtest/gtest.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::security {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::system_clock;

struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
using Cert = std::unique_ptr<X509, X509Free>;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Cert LoadCert(const fs::path& p) {
  FILE* f = std::fopen(p.c_str(), "r");
  if (f == nullptr) return nullptr;
  Cert cert(PEM_read_X509(f, nullptr, nullptr, nullptr));
  std::fclose(f);
  return cert;
}

// The subject as Fast DDS 2.9's PKIDH.cpp prints it, computed here independently.
std::string FastDdsSubject(X509* cert) {
  BIO* bio = BIO_new(BIO_s_mem());
  X509_NAME_print_ex(bio, X509_get_subject_name(cert), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio, &data);
  std::string s(data, static_cast<std::size_t>(n));
  BIO_free(bio);
  return s;
}

// X509_verify_cert of `cert` against the single trusted `ca`.
bool ChainsTo(X509* cert, X509* ca) {
  X509_STORE* store = X509_STORE_new();
  X509_STORE_add_cert(store, ca);
  X509_STORE_CTX* ctx = X509_STORE_CTX_new();
  X509_STORE_CTX_init(ctx, store, cert, nullptr);
  const bool ok = X509_verify_cert(ctx) == 1;
  X509_STORE_CTX_free(ctx);
  X509_STORE_free(store);
  ERR_clear_error();
  return ok;
}

unsigned Mode(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 0777;
}

double DaysFromNow(Clock::time_point t) {
  return std::chrono::duration<double>(t - Clock::now()).count() / 86400.0;
}

std::string StripCr(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '\r'), s.end());
  return s;
}

template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "amdtdc_keystore_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    root_ = tmpl;
    keys_ = root_ / "keys";
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path Enclave(const std::string& name) const { return EnclaveDir(keys_, name); }

  fs::path root_;
  fs::path keys_;
};

TEST_F(Keystore, InitMakesACaThatMaySignCertificatesAndDocuments) {
  InitKeystore(keys_, "Tower Co");
  EXPECT_EQ(Mode(keys_ / "private/ca.key.pem"), 0600u);
  const Cert ca = LoadCert(keys_ / "public/ca.cert.pem");
  ASSERT_TRUE(ca);
  EXPECT_EQ(X509_get_version(ca.get()), X509_VERSION_3);
  EXPECT_EQ(X509_check_ca(ca.get()), 1);
  EXPECT_TRUE(X509_get_extension_flags(ca.get()) & EXFLAG_CA);
  const uint32_t usage = X509_get_key_usage(ca.get());
  EXPECT_EQ(usage, static_cast<uint32_t>(KU_KEY_CERT_SIGN | KU_CRL_SIGN | KU_DIGITAL_SIGNATURE));
  EXPECT_EQ(FastDdsSubject(ca.get()), "CN=amdtdc CA,O=Tower Co");
  EXPECT_EQ(X509_check_issued(ca.get(), ca.get()), X509_V_OK);
  EXPECT_EQ(X509_verify(ca.get(), X509_get0_pubkey(ca.get())), 1);
  char group[64] = {};
  ASSERT_EQ(EVP_PKEY_get_group_name(X509_get0_pubkey(ca.get()), group, sizeof group, nullptr), 1);
  EXPECT_STREQ(group, "prime256v1");
  EXPECT_NEAR(DaysFromNow(ReadCertificate(keys_ / "public/ca.cert.pem").not_after), 3652, 1);
}

TEST_F(Keystore, InitTwiceRefusesAndSaysHowToStartOver) {
  InitKeystore(keys_);
  const std::string before = Read(keys_ / "public/ca.cert.pem");
  EXPECT_EQ(InputErrorOf([&] { InitKeystore(keys_); }),
            keys_.string() + " already has a CA (" + (keys_ / "public/ca.cert.pem").string() +
                "): a new CA would invalidate every identity issued from it. To start over, "
                "remove " +
                (keys_ / "private").string() + " and " + (keys_ / "public").string() +
                " (or the whole keystore), run `amdtdc keys init " + keys_.string() +
                "` again and re-issue every identity");
  EXPECT_EQ(Read(keys_ / "public/ca.cert.pem"), before);
}

TEST_F(Keystore, InitRefusesAnOrganizationFastDdsWouldMisread) {
  EXPECT_EQ(InputErrorOf([&] { InitKeystore(keys_, "Acme, Inc"); }),
            "organization 'Acme, Inc' must not contain ','");
  EXPECT_FALSE(fs::exists(keys_ / "private/ca.key.pem"));
}

TEST_F(Keystore, IssuedCertificateChainsToTheCaWithTheIdentitysSubject) {
  InitKeystore(keys_, "Tower Co");
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  const Cert ca = LoadCert(keys_ / "public/ca.cert.pem");
  const Cert cert = LoadCert(Enclave("sensor") / "cert.pem");
  ASSERT_TRUE(ca && cert);
  EXPECT_TRUE(ChainsTo(cert.get(), ca.get()));
  EXPECT_EQ(X509_verify(cert.get(), X509_get0_pubkey(ca.get())), 1);
  EXPECT_EQ(FastDdsSubject(cert.get()), "CN=sensor,O=Tower Co");
  EXPECT_EQ(ReadCertificate(Enclave("sensor") / "cert.pem").issuer, "CN=amdtdc CA,O=Tower Co");
  EXPECT_EQ(X509_check_ca(cert.get()), 0);
  EXPECT_EQ(X509_get_key_usage(cert.get()), static_cast<uint32_t>(KU_DIGITAL_SIGNATURE));
  EXPECT_NEAR(DaysFromNow(ReadCertificate(Enclave("sensor") / "cert.pem").not_after), 731, 1);

  FILE* f = std::fopen((Enclave("sensor") / "key.pem").c_str(), "r");
  ASSERT_NE(f, nullptr);
  EVP_PKEY* key = PEM_read_PrivateKey(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  ASSERT_NE(key, nullptr);
  EXPECT_EQ(X509_check_private_key(cert.get(), key), 1);
  EVP_PKEY_free(key);
  EXPECT_EQ(Mode(Enclave("sensor") / "key.pem"), 0600u);
  EXPECT_EQ(Read(Enclave("sensor") / "identity_ca.cert.pem"), Read(keys_ / "public/ca.cert.pem"));
  EXPECT_EQ(Read(Enclave("sensor") / "permissions_ca.cert.pem"),
            Read(keys_ / "public/ca.cert.pem"));
}

TEST_F(Keystore, CertificateOfAnotherCaDoesNotChain) {
  InitKeystore(keys_);
  InitKeystore(root_ / "other");
  IssueIdentity(root_ / "other", "controller", Protection::kEncrypt);
  const Cert ca = LoadCert(keys_ / "public/ca.cert.pem");
  const Cert foreign = LoadCert(EnclaveDir(root_ / "other", "controller") / "cert.pem");
  EXPECT_FALSE(ChainsTo(foreign.get(), ca.get()));
}

TEST_F(Keystore, SignedDocumentsVerifyWithTheCaAndHoldTheXml) {
  InitKeystore(keys_);
  IssueIdentity(keys_, "plant", Protection::kSign);
  const fs::path ca = keys_ / "public/ca.cert.pem";
  for (const auto& [p7s, xml] :
       {std::pair{keys_ / "public/governance.p7s", keys_ / "public/governance.xml"},
        std::pair{Enclave("plant") / "permissions.p7s", Enclave("plant") / "permissions.xml"}}) {
    const std::string smime = Read(p7s);
    EXPECT_EQ(smime.rfind("MIME-Version: 1.0", 0), 0u) << p7s;
    EXPECT_NE(smime.find("Content-Type: multipart/signed"), std::string::npos);
    EXPECT_NE(smime.find("Content-Type: text/plain"), std::string::npos);
    const std::optional<std::string> content = VerifySmime(smime, ca);
    ASSERT_TRUE(content) << p7s;
    EXPECT_EQ(StripCr(*content), Read(xml));
  }
  EXPECT_EQ(Read(Enclave("plant") / "governance.p7s"), Read(keys_ / "public/governance.p7s"));
  EXPECT_EQ(Read(keys_ / "public/governance.xml"), GovernanceXml(Protection::kSign));
}

TEST_F(Keystore, VerifyRejectsATamperedDocumentAndAForeignCa) {
  InitKeystore(keys_);
  InitKeystore(root_ / "other");
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  const std::string smime = Read(Enclave("sensor") / "permissions.p7s");
  EXPECT_FALSE(VerifySmime(smime, root_ / "other/public/ca.cert.pem"));
  const std::string tampered =
      std::regex_replace(smime, std::regex("amdtdc/measurement"), "amdtdc/command");
  ASSERT_NE(tampered, smime);
  EXPECT_FALSE(VerifySmime(tampered, keys_ / "public/ca.cert.pem"));
}

TEST_F(Keystore, PermissionsSubjectIsTheCertificateSubjectAsFastDdsCompares) {
  InitKeystore(keys_);
  IssueIdentity(keys_, "controller", Protection::kEncrypt);
  std::smatch m;
  const std::string xml = Read(Enclave("controller") / "permissions.xml");
  ASSERT_TRUE(std::regex_search(xml, m, std::regex("<subject_name>([^<]*)</subject_name>")));
  const Cert cert = LoadCert(Enclave("controller") / "cert.pem");
  EXPECT_EQ(m[1].str(), FastDdsSubject(cert.get()));
  EXPECT_EQ(m[1].str(), "CN=controller,O=amdtdc");
  EXPECT_NE(xml.find("<publish>\n          <topics>\n            <topic>amdtdc/command</topic>"),
            std::string::npos);
}

TEST_F(Keystore, ReissuingReplacesTheKeyAndCertificate) {
  InitKeystore(keys_);
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  const std::string key = Read(Enclave("sensor") / "key.pem");
  const std::string cert = Read(Enclave("sensor") / "cert.pem");
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  EXPECT_NE(Read(Enclave("sensor") / "key.pem"), key);
  EXPECT_NE(Read(Enclave("sensor") / "cert.pem"), cert);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(keys_ / "enclaves")) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "sensor");
  }
  EXPECT_EQ(entries, 1);
}

TEST_F(Keystore, IssueRefusesAnotherProtectionButIssueAllChangesIt) {
  InitKeystore(keys_);
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  EXPECT_EQ(KeystoreProtection(keys_), Protection::kEncrypt);
  const std::string error = InputErrorOf([&] { IssueIdentity(keys_, "plant", Protection::kSign); });
  EXPECT_NE(error.find("is the governance for --protection encrypt, not for --protection sign: "
                       "one keystore has one governance"),
            std::string::npos)
      << error;
  EXPECT_FALSE(fs::exists(Enclave("plant")));

  IssueAll(keys_, {"sensor", "plant", "sensor"}, Protection::kSign);
  EXPECT_EQ(KeystoreProtection(keys_), Protection::kSign);
  EXPECT_EQ(Read(Enclave("sensor") / "governance.p7s"), Read(keys_ / "public/governance.p7s"));
  EXPECT_EQ(Read(Enclave("plant") / "governance.p7s"), Read(keys_ / "public/governance.p7s"));
}

TEST_F(Keystore, IssueAllChecksEveryNameFirst) {
  InitKeystore(keys_);
  EXPECT_NE(InputErrorOf([&] {
              IssueAll(keys_, {"sensor", "actuator"}, Protection::kEncrypt);
            }).find("unknown identity 'actuator'"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(Enclave("sensor")));
  EXPECT_FALSE(fs::exists(keys_ / "public/governance.p7s"));
}

TEST_F(Keystore, IssueWithoutACaSaysToInit) {
  EXPECT_EQ(InputErrorOf([&] { IssueIdentity(keys_, "sensor", Protection::kEncrypt); }),
            keys_.string() + " has no CA (" + (keys_ / "public/ca.cert.pem").string() +
                " is missing): create it with `amdtdc keys init " + keys_.string() + "`");
}

TEST_F(Keystore, SecurityPropertiesPointAtTheEnclaveWithAbsoluteFileUris) {
  InitKeystore(keys_);
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  const auto props = SecurityProperties(keys_, "sensor");
  ASSERT_EQ(props.size(), 9u);
  const std::string dir = "file://" + fs::absolute(Enclave("sensor")).lexically_normal().string();
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", dir + "/identity_ca.cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", dir + "/cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", dir + "/key.pem"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca",
       dir + "/permissions_ca.cert.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", dir + "/governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", dir + "/permissions.p7s"},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  EXPECT_EQ(props, expected);
  EXPECT_EQ(dir.rfind("file:///", 0), 0u);
}

TEST_F(Keystore, SecurityPropertiesOfAMissingEnclaveNameTheFix) {
  InitKeystore(keys_);
  const fs::path enclave = fs::absolute(Enclave("sensor")).lexically_normal();
  EXPECT_EQ(InputErrorOf([&] { SecurityProperties(keys_, "sensor"); }),
            "no enclave for identity sensor in keystore " + keys_.string() + " (" +
                enclave.string() + "): issue it with `amdtdc keys issue " + keys_.string() +
                " --identity sensor`");
  IssueIdentity(keys_, "sensor", Protection::kEncrypt);
  fs::remove(Enclave("sensor") / "permissions.p7s");
  EXPECT_EQ(InputErrorOf([&] { SecurityProperties(keys_, "sensor"); }),
            (enclave / "permissions.p7s").string() +
                " is missing: issue identity sensor again with `amdtdc keys issue " +
                keys_.string() + " --identity sensor`");
}

}  // namespace
}  // namespace amdtdc::security
