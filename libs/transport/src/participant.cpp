#include "amdtdc/transport/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <system_error>

#include "participant_impl.hpp"

namespace amdtdc::transport {
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Fast DDS maps domain d to UDP ports 7400 + 250 d + ...: above 232 they pass 65535.
constexpr int kMaxDomain = 232;
constexpr const char* kQosFileName = "amdtdc_qos.xml";

std::filesystem::path ExistingOrEmpty(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) ? p.lexically_normal() : std::filesystem::path{};
}

}  // namespace

std::filesystem::path DefaultQosFile() {
  if (const char* env = std::getenv("AMDTDC_QOS_FILE"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto next_to_exe =
        ExistingOrEmpty(exe.parent_path() / ".." / ".." / "deploy" / "qos" / kQosFileName);
    if (!next_to_exe.empty()) return next_to_exe;
  }
  return AMDTDC_QOS_SOURCE_FILE;
}

std::string Participant::Impl::Describe() const {
  return "participant '" + name + "' (domain " + std::to_string(domain) + ")";
}

dds::Topic* Participant::Impl::TopicFor(const std::string& topic, dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string type_name = type.get_type_name();
  if (auto it = topics_.find(topic); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw TransportError("topic '" + topic + "' of " + Describe() + " already has type " +
                           it->second->get_type_name() + ", not " + type_name +
                           ": use one message type per topic (messages.hpp)");
    }
    return it->second;
  }
  if (participant->find_type(type_name).empty() &&
      type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("type " + type_name + " could not be registered in " + Describe());
  }
  dds::Topic* t = participant->create_topic(topic, type_name, dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) {
    throw TransportError("topic '" + topic + "' (type " + type_name + ") could not be created in " +
                         Describe() + ": another part of this process may use the name with " +
                         "another type");
  }
  topics_.emplace(topic, t);
  return t;
}

Participant::Impl::~Impl() {
  if (participant == nullptr) return;
  // Deletes the publisher, subscriber, topics and any writer or reader still alive.
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

Participant::Participant(const ParticipantOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& p = *impl_;
  p.name = options.name.empty() ? std::string("amdtdc") : options.name;
  p.domain = options.domain;
  if (options.domain < 0 || options.domain > kMaxDomain) {
    throw TransportError("DDS domain " + std::to_string(options.domain) + " of participant '" +
                         p.name + "' is out of range: must be 0.." + std::to_string(kMaxDomain));
  }
  const std::filesystem::path file = options.qos_file.empty() ? DefaultQosFile() : options.qos_file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw TransportError("QoS file '" + file.string() + "' not found: set AMDTDC_QOS_FILE (or " +
                         "ParticipantOptions::qos_file) to deploy/qos/" + kQosFileName);
  }
  // Fast DDS remembers loaded files by name: one spelling per file, or it loads it twice.
  p.qos_file = std::filesystem::weakly_canonical(file, ec);
  if (ec) p.qos_file = file;

  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(p.qos_file.string()) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("QoS file '" + p.qos_file.string() + "' could not be loaded by Fast " +
                         "DDS: check the XML against the Fast DDS 2.9 profiles schema, and that " +
                         "no other file loaded in this process defines the same profile names");
  }
  // From the named profile, not PARTICIPANT_QOS_DEFAULT: a modified copy of the default would
  // silently drop an XML default profile's values (FASTDDS_NOTES pitfall 3).
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile::kParticipant, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw TransportError(std::string("QoS profile '") + profile::kParticipant + "' not found in " +
                         p.qos_file.string() + ": check AMDTDC_QOS_FILE");
  }
  qos.name(p.name);
  p.participant = factory->create_participant(static_cast<dds::DomainId_t>(options.domain), qos);
  if (p.participant == nullptr) {
    throw TransportError("DDS " + p.Describe() + " could not be created from profile '" +
                         profile::kParticipant + "' in " + p.qos_file.string() +
                         ": check its transport and discovery settings (Fast DDS logged why)");
  }
  p.publisher = p.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  p.subscriber = p.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (p.publisher == nullptr || p.subscriber == nullptr) {
    throw TransportError("DDS publisher or subscriber of " + p.Describe() +
                         " could not be created (Fast DDS logged why)");
  }
}

Participant::~Participant() = default;

}  // namespace amdtdc::transport
