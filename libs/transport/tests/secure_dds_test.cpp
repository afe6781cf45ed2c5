// The keystore's identities on real Fast DDS 2.9 participants (DDS Security builtin plugins,
// UDPv4 on 127.0.0.1 only): who matches whom, and who is refused.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "amdtdc/security/keystore.hpp"
#include "loopPubSubTypes.h"

namespace amdtdc::security {
namespace {

namespace fs = std::filesystem;
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using Properties = std::vector<std::pair<std::string, std::string>>;

constexpr auto kMatchTimeout = 8s;  // discovery and the authentication handshake
constexpr auto kQuietTime = 3s;     // how long a refused party is watched after data flows

// A domain in 150..199 that no other test process holds: an exclusive lock on a file in /tmp
// (the naming of tests/test_util.hpp's UniqueDomain), held until this process ends.
int LockDomain() {
  for (int i = 0; i < 50; ++i) {
    const int domain = 150 + (static_cast<int>(getpid()) + i) % 50;
    const std::string lock = "/tmp/amdtdc-test-domain-" + std::to_string(domain) + ".lock";
    const int fd = open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;
    if (fd >= 0) close(fd);
  }
  return -1;
}

// Fast DDS's log, kept for the assertions; errors still go to stderr. The warnings matter here
// (why a handshake failed), but the stdout consumer would print thousands of "No key material
// yet" ones.
class LogRecorder : public dds::LogConsumer {
 public:
  void Consume(const dds::Log::Entry& e) override {
    if (e.kind == dds::Log::Error) {
      std::fprintf(stderr, "[%s Error] %s\n", e.context.category, e.message.c_str());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(e.message);
  }
  static void Clear() {
    dds::Log::Flush();
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.clear();
  }
  /// Whether a message containing `text` was logged (after flushing the log thread).
  static bool Logged(const std::string& text) {
    dds::Log::Flush();
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& m : messages_) {
      if (m.find(text) != std::string::npos) return true;
    }
    return false;
  }

 private:
  static inline std::mutex mutex_;
  static inline std::vector<std::string> messages_;
};

bool WaitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

// A self-signed "CN=controller,O=amdtdc" certificate (its own CA) and its key: what someone
// without the keystore's CA key can make.
void MakeSelfSignedController(const fs::path& cert_file, const fs::path& key_file) {
  EVP_PKEY_CTX* kctx = EVP_PKEY_CTX_new_from_name(nullptr, "EC", nullptr);
  EVP_PKEY* key = nullptr;
  ASSERT_EQ(EVP_PKEY_keygen_init(kctx), 1);
  ASSERT_EQ(EVP_PKEY_CTX_set_group_name(kctx, "P-256"), 1);
  ASSERT_EQ(EVP_PKEY_generate(kctx, &key), 1);
  EVP_PKEY_CTX_free(kctx);
  X509* cert = X509_new();
  X509_set_version(cert, X509_VERSION_3);
  ASN1_INTEGER_set(X509_get_serialNumber(cert), 4242);
  X509_gmtime_adj(X509_getm_notBefore(cert), -86400);
  X509_gmtime_adj(X509_getm_notAfter(cert), 86400L * 365);
  X509_NAME* name = X509_get_subject_name(cert);
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("amdtdc"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("controller"), -1, -1, 0);
  X509_set_issuer_name(cert, name);
  X509_set_pubkey(cert, key);
  for (const auto& [nid, value] :
       {std::pair{NID_basic_constraints, "critical,CA:TRUE"},
        std::pair{NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature"}}) {
    X509V3_CTX ctx;
    X509V3_set_ctx_nodb(&ctx);
    X509V3_set_ctx(&ctx, cert, cert, nullptr, nullptr, 0);
    X509_EXTENSION* ext = X509V3_EXT_nconf_nid(nullptr, &ctx, nid, value);
    ASSERT_NE(ext, nullptr);
    X509_add_ext(cert, ext, -1);
    X509_EXTENSION_free(ext);
  }
  ASSERT_GT(X509_sign(cert, key, EVP_sha256()), 0);
  FILE* f = std::fopen(cert_file.c_str(), "w");
  PEM_write_X509(f, cert);
  std::fclose(f);
  f = std::fopen(key_file.c_str(), "w");
  PEM_write_PrivateKey(f, key, nullptr, nullptr, 0, nullptr, nullptr);
  std::fclose(f);
  X509_free(cert);
  EVP_PKEY_free(key);
}

// One participant with (or without) security, and its endpoints; deletes them all.
class Node {
 public:
  Node(int domain, const std::string& name, const Properties& security) {
    dds::DomainParticipantQos qos;  // built-in defaults on purpose: no XML profile involved
    qos.name(name);
    for (const auto& [key, value] : security)
      qos.properties().properties().emplace_back(key, value);
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = {"127.0.0.1"};
    udp->maxInitialPeersRange = 16;
    qos.transport().user_transports = {udp};
    qos.transport().use_builtin_transports = false;
    eprosima::fastrtps::rtps::Locator_t local;
    local.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(local, "127.0.0.1");
    auto& builtin = qos.wire_protocol().builtin;
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(local);
    builtin.initialPeersList.clear();
    builtin.initialPeersList.push_back(local);
    qos.wire_protocol().default_unicast_locator_list.clear();
    qos.wire_protocol().default_unicast_locator_list.push_back(local);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (participant_ == nullptr) return;
    dds::TypeSupport(new idl::PlantOutputPubSubType()).register_type(participant_);
    dds::TypeSupport(new idl::MeasurementPubSubType()).register_type(participant_);
    dds::TypeSupport(new idl::CommandPubSubType()).register_type(participant_);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Node() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  dds::DomainParticipant* participant() const { return participant_; }

  bool HasProperty(const std::string& name, const std::string& value) const {
    for (const auto& p : participant_->get_qos().properties().properties()) {
      if (p.name() == name && p.value() == value) return true;
    }
    return false;
  }

  dds::DataWriter* Writer(const std::string& topic, const std::string& type) {
    return publisher_->create_datawriter(Topic(topic, type), WriterQos());
  }
  dds::DataReader* Reader(const std::string& topic, const std::string& type) {
    return subscriber_->create_datareader(Topic(topic, type), ReaderQos());
  }

 private:
  dds::Topic* Topic(const std::string& name, const std::string& type) {
    if (dds::TopicDescription* t = participant_->lookup_topicdescription(name)) {
      return static_cast<dds::Topic*>(t);
    }
    return participant_->create_topic(name, type, dds::TOPIC_QOS_DEFAULT);
  }
  static dds::DataWriterQos WriterQos() {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.data_sharing().off();
    return q;
  }
  static dds::DataReaderQos ReaderQos() {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.data_sharing().off();
    return q;
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

int PublicationsMatched(dds::DataWriter* w) {
  dds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}
int SubscriptionsMatched(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

// Samples of type T taken from `r`.
template <typename T>
std::vector<T> Take(dds::DataReader* r) {
  std::vector<T> out;
  T sample;
  dds::SampleInfo info;
  while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) out.push_back(sample);
  }
  return out;
}

class SecureDds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // No XML profile may sneak in (FASTDDS_NOTES 8): the participants' QoS are built here.
    unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    dds::DomainParticipantFactory::get_instance()->load_profiles();
    dds::Log::ClearConsumers();
    dds::Log::RegisterConsumer(std::make_unique<LogRecorder>());
    dds::Log::SetVerbosity(dds::Log::Warning);
    eprosima::fastrtps::LibrarySettingsAttributes library;
    library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;  // through the wire
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);

    std::string tmpl = (fs::temp_directory_path() / "amdtdc_secure_dds_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    root_ = tmpl;
    keys_ = root_ / "keys";
    InitKeystore(keys_);
    IssueAll(keys_, {"plant", "sensor", "controller"}, Protection::kEncrypt);
    InitKeystore(root_ / "signed");
    IssueAll(root_ / "signed", {"plant", "sensor", "controller"}, Protection::kSign);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    domain_ = LockDomain();
    ASSERT_GE(domain_, 0) << "no free domain in 150..199";
  }

  static Properties Identity(const std::string& name) { return SecurityProperties(keys_, name); }

  static inline fs::path root_;
  static inline fs::path keys_;
  int domain_ = -1;
};

// The plant publishes plant output and the sensor receives it, with identities of `keystore`.
void ExpectPlantOutputFlows(int domain, const fs::path& keystore) {
  Node plant(domain, "plant", SecurityProperties(keystore, "plant"));
  Node sensor(domain, "sensor", SecurityProperties(keystore, "sensor"));
  ASSERT_NE(plant.participant(), nullptr);
  ASSERT_NE(sensor.participant(), nullptr);
  EXPECT_TRUE(plant.HasProperty("dds.sec.auth.plugin", "builtin.PKI-DH"));
  EXPECT_TRUE(plant.HasProperty("dds.sec.access.plugin", "builtin.Access-Permissions"));
  EXPECT_TRUE(sensor.HasProperty("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"));

  dds::DataWriter* w = plant.Writer("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  dds::DataReader* r = sensor.Reader("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  ASSERT_NE(w, nullptr);
  ASSERT_NE(r, nullptr);
  ASSERT_TRUE(WaitFor([&] { return PublicationsMatched(w) == 1; }, kMatchTimeout));

  idl::PlantOutput out;
  out.k(7);
  out.accel_mps2(0.25);
  std::vector<idl::PlantOutput> got;
  ASSERT_TRUE(WaitFor(
      [&] {
        w->write(&out);
        for (const auto& s : Take<idl::PlantOutput>(r)) got.push_back(s);
        return !got.empty();
      },
      kMatchTimeout));
  EXPECT_EQ(got.front().k(), 7u);
  EXPECT_EQ(got.front().accel_mps2(), 0.25);
}

TEST_F(SecureDds, PlantOutputReachesTheSensorEncrypted) { ExpectPlantOutputFlows(domain_, keys_); }

// amdtdc/plant_output samples are 77 bytes: the size Fast DDS 2.9.1's payload-level SIGN
// fails on (policy.cpp); the governance signs submessages instead.
TEST_F(SecureDds, PlantOutputReachesTheSensorSigned) {
  ExpectPlantOutputFlows(domain_, root_ / "signed");
}

TEST_F(SecureDds, MeasurementsReachTheControllerSigned) {
  Node sensor(domain_, "sensor", SecurityProperties(root_ / "signed", "sensor"));
  Node controller(domain_, "controller", SecurityProperties(root_ / "signed", "controller"));
  ASSERT_NE(sensor.participant(), nullptr);
  ASSERT_NE(controller.participant(), nullptr);
  dds::DataWriter* w = sensor.Writer("amdtdc/measurement", "amdtdc::idl::Measurement");
  dds::DataReader* r = controller.Reader("amdtdc/measurement", "amdtdc::idl::Measurement");
  ASSERT_TRUE(w && r);
  idl::Measurement m;
  m.k(3);
  m.disp_m(0.125);
  std::vector<idl::Measurement> got;
  ASSERT_TRUE(WaitFor(
      [&] {
        w->write(&m);
        for (const auto& s : Take<idl::Measurement>(r)) got.push_back(s);
        return !got.empty();
      },
      kMatchTimeout));
  EXPECT_EQ(got.front().k(), 3u);
  EXPECT_EQ(got.front().disp_m(), 0.125);
}

TEST_F(SecureDds, AParticipantWithoutSecurityReceivesNothing) {
  Node plant(domain_, "plant", Identity("plant"));
  Node sensor(domain_, "sensor", Identity("sensor"));
  Node eavesdropper(domain_, "eavesdropper", {});
  Node impostor(domain_, "impostor", {});  // control: unsecured participants do match each other
  ASSERT_NE(plant.participant(), nullptr);
  ASSERT_NE(sensor.participant(), nullptr);
  ASSERT_NE(eavesdropper.participant(), nullptr);
  ASSERT_NE(impostor.participant(), nullptr);
  EXPECT_FALSE(eavesdropper.HasProperty("dds.sec.auth.plugin", "builtin.PKI-DH"));
  dds::DataWriter* w = plant.Writer("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  dds::DataReader* r = sensor.Reader("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  dds::DataReader* spy = eavesdropper.Reader("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  dds::DataWriter* fake = impostor.Writer("amdtdc/plant_output", "amdtdc::idl::PlantOutput");
  ASSERT_TRUE(w && r && spy && fake);

  constexpr unsigned long long kFakeK = 1000000;  // the impostor's sample numbers
  idl::PlantOutput out;
  idl::PlantOutput forged;
  forged.k(kFakeK);
  std::vector<idl::PlantOutput> at_sensor;
  std::vector<idl::PlantOutput> at_spy;
  auto exchange = [&] {
    out.k(out.k() + 1);
    w->write(&out);
    fake->write(&forged);
    for (const auto& s : Take<idl::PlantOutput>(r)) at_sensor.push_back(s);
    for (const auto& s : Take<idl::PlantOutput>(spy)) at_spy.push_back(s);
  };
  ASSERT_TRUE(WaitFor(
      [&] {
        exchange();
        return !at_sensor.empty() && !at_spy.empty();
      },
      kMatchTimeout))
      << "sensor got " << at_sensor.size() << ", eavesdropper got " << at_spy.size();
  const auto quiet_end = Clock::now() + kQuietTime;
  while (Clock::now() < quiet_end) {
    exchange();
    std::this_thread::sleep_for(20ms);
  }
  // The eavesdropper hears the impostor only; the sensor hears the plant only.
  for (const auto& s : at_spy) EXPECT_EQ(s.k(), kFakeK);
  for (const auto& s : at_sensor) EXPECT_LT(s.k(), kFakeK);
  EXPECT_EQ(SubscriptionsMatched(spy), 1);
  EXPECT_EQ(SubscriptionsMatched(r), 1);
  EXPECT_EQ(PublicationsMatched(w), 1);
  EXPECT_EQ(PublicationsMatched(fake), 1);
}

TEST_F(SecureDds, TheSensorsIdentityCannotCommandTheActuator) {
  Node sensor(domain_, "sensor", Identity("sensor"));
  ASSERT_NE(sensor.participant(), nullptr);
  EXPECT_NE(sensor.Writer("amdtdc/measurement", "amdtdc::idl::Measurement"), nullptr);
  EXPECT_EQ(sensor.Writer("amdtdc/command", "amdtdc::idl::Command"), nullptr);
  EXPECT_EQ(sensor.Reader("amdtdc/command", "amdtdc::idl::Command"), nullptr);
  EXPECT_TRUE(LogRecorder::Logged("amdtdc/command topic not found in allow rule"));
  // A topic no governance rule covers cannot be used at all.
  EXPECT_EQ(sensor.Writer("other/measurement", "amdtdc::idl::Measurement"), nullptr);
}

TEST_F(SecureDds, ASelfSignedControllerCannotJoin) {
  const fs::path rogue = root_ / "rogue";
  fs::create_directories(rogue);
  MakeSelfSignedController(rogue / "cert.pem", rogue / "key.pem");
  // Everything else is the real controller's: its CA, governance and signed permissions (whose
  // subject, CN=controller,O=amdtdc, is the rogue certificate's too).
  Properties stolen = Identity("controller");
  auto set = [&](Properties props, const std::string& key, const fs::path& file) {
    for (auto& [k, v] : props) {
      if (k == key) v = "file://" + file.string();
    }
    return props;
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  stolen = set(stolen, auth + "identity_certificate", rogue / "cert.pem");
  stolen = set(stolen, auth + "private_key", rogue / "key.pem");

  // Trusting the real CA, its own certificate does not verify: no participant.
  {
    Node refused(domain_, "rogue-controller", stolen);
    EXPECT_EQ(refused.participant(), nullptr);
  }
  LogRecorder::Clear();

  // Trusting itself, it starts, but the others reject its certificate: it never matches.
  Node sensor(domain_, "sensor", Identity("sensor"));
  Node controller(domain_, "controller", Identity("controller"));
  Node rogue_node(domain_, "rogue-controller",
                  set(stolen, auth + "identity_ca", rogue / "cert.pem"));
  ASSERT_NE(sensor.participant(), nullptr);
  ASSERT_NE(controller.participant(), nullptr);
  dds::DataWriter* w = sensor.Writer("amdtdc/measurement", "amdtdc::idl::Measurement");
  dds::DataReader* r = controller.Reader("amdtdc/measurement", "amdtdc::idl::Measurement");
  ASSERT_TRUE(w && r);
  dds::DataReader* spy = nullptr;
  if (rogue_node.participant() != nullptr) {
    spy = rogue_node.Reader("amdtdc/measurement", "amdtdc::idl::Measurement");
  }
  idl::Measurement m;
  int received = 0;
  ASSERT_TRUE(WaitFor(
      [&] {
        m.k(m.k() + 1);
        w->write(&m);
        received += static_cast<int>(Take<idl::Measurement>(r).size());
        return received > 0;
      },
      kMatchTimeout));
  const auto quiet_end = Clock::now() + kQuietTime;
  int spied = 0;
  while (Clock::now() < quiet_end) {
    m.k(m.k() + 1);
    w->write(&m);
    if (spy != nullptr) spied += static_cast<int>(Take<idl::Measurement>(spy).size());
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(PublicationsMatched(w), 1);  // the real controller only
  EXPECT_EQ(spied, 0);
  if (spy != nullptr) {
    EXPECT_EQ(SubscriptionsMatched(spy), 0);
    // Refused in the handshake, for its certificate (not for want of discovery). Which side
    // verifies first, and so which OpenSSL reason is logged, depends on the GUIDs.
    EXPECT_TRUE(LogRecorder::Logged("Invalidation error of certificate"));
  }
}

}  // namespace
}  // namespace amdtdc::security
