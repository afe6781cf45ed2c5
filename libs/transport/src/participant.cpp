#include "amdtdc/transport/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <cmath>
#include <system_error>

#include "participant_impl.hpp"

namespace amdtdc::transport {
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Fast DDS maps domain d to UDP ports 7400 + 250 d + ...: above 232 they pass 65535.
constexpr int kMaxDomain = 232;
constexpr const char* kQosFileName = "amdtdc_qos.xml";

// Initial peers: every announcement goes to each host's ports of participant ids
// 0..kPeersPerHost-1, present or not (each absent one costs the host an ICMP reply). A host
// runs at most the five services, the standby, the recorder, the dashboard, its launcher and
// an operator's ctl or replay: 12.
constexpr std::uint32_t kPeersPerHost = 12;

namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

Locator_t Udp4(const std::string& address) {
  Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  l.port = 0;  // Fast DDS fills in the well-known port of each participant
  IPLocator::setIPv4(l, address);
  return l;
}

/// Unicast only, bound to this host's address, discovery sent to every host of the site.
void ApplyNetwork(const NetworkOptions& n, dds::DomainParticipantQos& qos) {
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  for (const auto& t : qos.transport().user_transports) {
    if (auto u = std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(t)) *udp = *u;
  }
  udp->maxInitialPeersRange = kPeersPerHost;
  if (!n.bind_address.empty()) udp->interfaceWhiteList = {n.bind_address};
  qos.transport().user_transports = {udp};
  qos.transport().use_builtin_transports = false;
  auto& wire = qos.wire_protocol();
  auto& builtin = wire.builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  wire.default_multicast_locator_list.clear();
  wire.default_unicast_locator_list.clear();
  if (!n.bind_address.empty()) {
    builtin.metatrafficUnicastLocatorList.push_back(Udp4(n.bind_address));
    wire.default_unicast_locator_list.push_back(Udp4(n.bind_address));
  }
  for (const std::string& peer : n.peers) builtin.initialPeersList.push_back(Udp4(peer));
  if (n.lease_s > 0) {
    auto duration = [](double s) {
      const auto sec = static_cast<std::int32_t>(std::floor(s));
      const auto ns = static_cast<std::uint32_t>(std::llround((s - sec) * 1e9));
      return eprosima::fastrtps::Duration_t(sec, ns);
    };
    builtin.discovery_config.leaseDuration = duration(n.lease_s);
    builtin.discovery_config.leaseDuration_announcementperiod = duration(n.lease_s / 4);
  }
}

bool HasProperty(const dds::DomainParticipantQos& qos, const std::string& name,
                 const std::string& value) {
  for (const auto& p : qos.properties().properties()) {
    if (p.name() == name && p.value() == value) return true;
  }
  return false;
}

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
  p.secured = !options.security.empty();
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
  if (!options.network.empty()) ApplyNetwork(options.network, qos);
  for (const auto& [name, value] : options.security.properties) {
    qos.properties().properties().emplace_back(name, value);
  }
  p.participant = factory->create_participant(static_cast<dds::DomainId_t>(options.domain), qos);
  if (p.participant == nullptr && !options.security.empty()) {
    throw TransportError("secured DDS " + p.Describe() + " could not be created: Fast DDS " +
                         "refused its identity, permissions or governance (it logged why); " +
                         "check the keystore with `amdtdc keys issue` and that the " +
                         "certificates come from the site's CA");
  }
  if (p.participant == nullptr) {
    throw TransportError("DDS " + p.Describe() + " could not be created from profile '" +
                         profile::kParticipant + "' in " + p.qos_file.string() +
                         ": check its transport and discovery settings (Fast DDS logged why)");
  }
  // Fast DDS falls back to no security without an error if its properties were lost on the
  // way (FASTDDS_NOTES pitfall 8): check what the participant really runs with.
  if (!options.security.empty()) {
    const dds::DomainParticipantQos& in_effect = p.participant->get_qos();
    for (const auto& [name, value] : options.security.properties) {
      if (HasProperty(in_effect, name, value)) continue;
      dds::DomainParticipantFactory::get_instance()->delete_participant(p.participant);
      p.participant = nullptr;
      throw TransportError("DDS " + p.Describe() + " was created without its security " +
                           "property " + name + ": refusing to run unsecured");
    }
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
