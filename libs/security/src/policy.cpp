#include "amdtdc/security/policy.hpp"

#include <algorithm>
#include <ctime>
#include <iterator>

#include "amdtdc/common/error.hpp"

namespace amdtdc::security {
namespace {

constexpr const char* kPlantOutput = "amdtdc/plant_output";
constexpr const char* kMeasurement = "amdtdc/measurement";
constexpr const char* kCommand = "amdtdc/command";
constexpr const char* kWind = "amdtdc/wind";
constexpr const char* kStatus = "amdtdc/status";
constexpr const char* kHeartbeat = "amdtdc/heartbeat";
constexpr const char* kEvent = "amdtdc/event";
constexpr const char* kDirective = "amdtdc/directive";
constexpr const char* kPlantState = "amdtdc/plant_state";
constexpr const char* kHostReport = "amdtdc/host_report";
constexpr const char* kActuator = "amdtdc/actuator";

constexpr const char* kLauncherPrefix = "launcher-";

std::vector<std::string> Every() { return {std::begin(kTopics), std::end(kTopics)}; }

// THE policy: who may publish (create a writer on) and subscribe (create a reader on) what.
// Least privilege per service: each publishes only what it produces and reads only what it
// consumes. Only the controllers may command the actuator (amdtdc/command) and only the
// supervisor may set its mode (amdtdc/actuator); the supervisor, dashboard, launchers and ctl
// may direct services (amdtdc/directive: start, stop, operators' requests to the supervisor). The
// recorder and the dashboard read everything; every service reads directives (start, stop,
// mode changes) and the services report heartbeats and events. The launchers of a site's
// hosts report to the coordinating one on amdtdc/host_report.
std::vector<Grant> MakePolicy() {
  return {
      {"wind", {kWind, kHeartbeat, kEvent}, {kDirective, kHeartbeat}},
      {"plant", {kPlantOutput, kPlantState, kHeartbeat, kEvent},
       {kCommand, kWind, kDirective, kActuator}},
      {"sensor", {kMeasurement, kHeartbeat, kEvent}, {kPlantOutput, kDirective}},
      {"controller", {kCommand, kHeartbeat, kEvent}, {kMeasurement, kDirective}},
      {"controller-standby", {kCommand, kHeartbeat, kEvent}, {kMeasurement, kDirective}},
      {"supervisor",
       {kStatus, kActuator, kHeartbeat, kEvent},
       {kHeartbeat, kEvent, kPlantOutput, kDirective, kStatus}},
      {"recorder", {kHeartbeat, kEvent}, Every()},
      {"dashboard", {kDirective, kEvent, kHeartbeat}, Every()},
      {LauncherIdentity("HOST"),
       {kDirective, kEvent, kHostReport},
       {kHeartbeat, kStatus, kEvent, kPlantOutput, kDirective, kHostReport}},
      {"ctl", {kDirective}, {kStatus, kHeartbeat, kEvent, kDirective}},
  };
}

bool Contains(const std::vector<std::string>& topics, std::string_view topic) {
  return std::find(topics.begin(), topics.end(), topic) != topics.end();
}

bool IsNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

std::string XmlEscape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Fast DDS's PermissionsParser reads "%Y-%m-%dT%T".
std::string DateTime(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string DomainsXml(const std::string& indent) {
  return indent + "<domains>\n" + indent + "  <id_range>\n" + indent + "    <min>" +
         std::to_string(kMinDomain) + "</min>\n" + indent + "    <max>" +
         std::to_string(kMaxDomain) + "</max>\n" + indent + "  </id_range>\n" + indent +
         "</domains>\n";
}

// clang-format off: XML templates read best one element a line.
// Fast DDS 2.9 requires the elements of a topic rule in exactly this order.
std::string TopicRuleXml(const std::string& expression, const char* metadata_kind,
                         const char* data_kind) {
  return "        <topic_rule>\n"
         "          <topic_expression>" +
         expression +
         "</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" +
         metadata_kind +
         "</metadata_protection_kind>\n"
         "          <data_protection_kind>" +
         data_kind +
         "</data_protection_kind>\n"
         "        </topic_rule>\n";
}
// clang-format on

// A loop topic's rule. Signing is done on the submessage (metadata SIGN), which covers the
// serialized sample inside it, and not on the payload (data SIGN): Fast DDS 2.9.1 mis-computes
// the length of a GMAC-only payload whose size is not a multiple of 4 (it counts the padding
// before the MAC as data), so every amdtdc/plant_output sample (77 bytes) fails its check
// ("EVP_DecryptFinal function returns an error"). Fixed upstream by eProsima/Fast-DDS PR #6498
// (3.x), not in 2.9.
std::string LoopRuleXml(const std::string& topic, Protection loop) {
  return loop == Protection::kSign ? TopicRuleXml(topic, "SIGN", "NONE")
                                   : TopicRuleXml(topic, "ENCRYPT", "ENCRYPT");
}

std::string TopicListXml(const char* element, const std::vector<std::string>& topics) {
  if (topics.empty()) return "";
  std::string xml = std::string("        <") + element + ">\n          <topics>\n";
  for (const std::string& t : topics) xml += "            <topic>" + XmlEscape(t) + "</topic>\n";
  return xml + "          </topics>\n        </" + element + ">\n";
}

}  // namespace

const char* ProtectionName(Protection protection) {
  return protection == Protection::kSign ? "sign" : "encrypt";
}

std::optional<Protection> ParseProtection(std::string_view text) {
  if (text == "encrypt") return Protection::kEncrypt;
  if (text == "sign") return Protection::kSign;
  return std::nullopt;
}

bool Grant::MayPublish(std::string_view topic) const { return Contains(publish, topic); }
bool Grant::MaySubscribe(std::string_view topic) const { return Contains(subscribe, topic); }

std::string LauncherIdentity(std::string_view host) { return kLauncherPrefix + std::string(host); }

const std::vector<Grant>& DefaultPolicy() {
  static const std::vector<Grant> policy = MakePolicy();
  return policy;
}

std::optional<std::string> IdentityNameError(std::string_view name) {
  if (name.empty() || name.size() > 64) {
    return "identity name '" + std::string(name) + "' must have 1 to 64 characters";
  }
  if (!std::all_of(name.begin(), name.end(), IsNameChar)) {
    return "identity name '" + std::string(name) + "' may only contain A-Z a-z 0-9 . _ -";
  }
  if (name.front() == '.' || name.front() == '-') {
    return "identity name '" + std::string(name) + "' must not start with '.' or '-'";
  }
  return std::nullopt;
}

Grant GrantFor(const std::string& name) {
  if (auto error = IdentityNameError(name)) throw InputError(*error);
  const std::string launcher = LauncherIdentity("HOST");
  const bool is_launcher =
      name.rfind(kLauncherPrefix, 0) == 0 && name.size() > std::string(kLauncherPrefix).size();
  std::string known;
  for (const Grant& g : DefaultPolicy()) {
    if (g.identity == name || (is_launcher && g.identity == launcher)) {
      Grant grant = g;
      grant.identity = name;
      return grant;
    }
    known += (known.empty() ? "" : ", ") + g.identity;
  }
  throw InputError("unknown identity '" + name + "': expected one of " + known);
}

std::string GovernanceXml(Protection loop) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- amdtdc governance (amdtdc keys issue). Loop topics (plant_output, measurement, "
      "command): " +
      std::string(loop == Protection::kSign ? "submessages SIGN" : "ENCRYPT") +
      "; every other amdtdc topic: ENCRYPT. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
      "omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n" +
      DomainsXml("      ") +
      "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      "      <enable_join_access_control>true</enable_join_access_control>\n"
      "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      // No whole-message protection on top: every amdtdc topic's submessages and samples are
      // protected by its own rule, and a second layer on every RTPS message made the 1 kHz loop
      // miss its period 28 times as often (three namespaces, 20 s: 4,670 late commands
      // against 163 with NONE; docs/security.md).
      "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      "      <topic_access_rules>\n";
  // Fast DDS applies the first rule whose expression matches: the loop topics before amdtdc/*.
  for (const char* topic : kLoopTopics) xml += LoopRuleXml(topic, loop);
  xml += TopicRuleXml("amdtdc/*", "ENCRYPT", "ENCRYPT");
  return xml +
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

// clang-format off
std::string PermissionsXml(const std::string& identity, const std::string& subject_name,
                           const Grant& grant, const Validity& validity) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"" + XmlEscape(identity) + "\">\n"
         "      <subject_name>" + XmlEscape(subject_name) + "</subject_name>\n"
         "      <validity>\n"
         "        <not_before>" + DateTime(validity.not_before) + "</not_before>\n"
         "        <not_after>" + DateTime(validity.not_after) + "</not_after>\n"
         "      </validity>\n"
         "      <allow_rule>\n" +
         DomainsXml("        ") + TopicListXml("publish", grant.publish) +
         TopicListXml("subscribe", grant.subscribe) +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}
// clang-format on

}  // namespace amdtdc::security
