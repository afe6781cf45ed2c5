#include "amdtdc/security/policy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <set>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::security {
namespace {

using std::chrono::system_clock;

std::string ErrorOf(const std::string& name) {
  try {
    GrantFor(name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Position of `needle` in `text` after `from`, failing the test if absent.
std::size_t Find(const std::string& text, const std::string& needle, std::size_t from = 0) {
  const std::size_t at = text.find(needle, from);
  EXPECT_NE(at, std::string::npos) << "no '" << needle << "' after " << from << " in\n" << text;
  return at;
}

TEST(Policy, OnlyControllersMayPublishCommands) {
  std::set<std::string> publishers;
  for (const Grant& g : DefaultPolicy()) {
    if (g.MayPublish("amdtdc/command")) publishers.insert(g.identity);
  }
  EXPECT_EQ(publishers, (std::set<std::string>{"controller", "controller-standby"}));
}

TEST(Policy, NamesOnlyKnownTopics) {
  const std::set<std::string> known(std::begin(kTopics), std::end(kTopics));
  for (const Grant& g : DefaultPolicy()) {
    for (const auto* list : {&g.publish, &g.subscribe}) {
      for (const std::string& t : *list) EXPECT_TRUE(known.count(t)) << g.identity << ": " << t;
    }
  }
}

TEST(Policy, EveryTopicHasAPublisherAndASubscriber) {
  for (const char* topic : kTopics) {
    const auto& p = DefaultPolicy();
    EXPECT_TRUE(std::any_of(p.begin(), p.end(), [&](const Grant& g) {
      return g.MayPublish(topic);
    })) << topic;
    EXPECT_TRUE(std::any_of(p.begin(), p.end(), [&](const Grant& g) {
      return g.MaySubscribe(topic);
    })) << topic;
  }
}

TEST(Policy, RecorderAndDashboardSubscribeToEveryTopic) {
  for (const char* name : {"recorder", "dashboard"}) {
    const Grant g = GrantFor(name);
    for (const char* topic : kTopics) EXPECT_TRUE(g.MaySubscribe(topic)) << name << " " << topic;
  }
}

TEST(Policy, SensorPublishesMeasurementsAndReadsPlantOutput) {
  const Grant g = GrantFor("sensor");
  EXPECT_EQ(g.publish,
            (std::vector<std::string>{"amdtdc/measurement", "amdtdc/heartbeat", "amdtdc/event"}));
  EXPECT_EQ(g.subscribe, (std::vector<std::string>{"amdtdc/plant_output", "amdtdc/directive"}));
}

TEST(Policy, LauncherGrantAppliesToEveryHost) {
  const Grant g = GrantFor("launcher-roof");
  EXPECT_EQ(g.identity, "launcher-roof");
  EXPECT_TRUE(g.MayPublish("amdtdc/directive"));
  EXPECT_FALSE(g.MayPublish("amdtdc/command"));
  EXPECT_TRUE(g.MaySubscribe("amdtdc/status"));
  EXPECT_TRUE(g.MayPublish("amdtdc/host_report"));
  EXPECT_TRUE(g.MaySubscribe("amdtdc/host_report"));
  EXPECT_EQ(LauncherIdentity("control"), "launcher-control");
}

TEST(Policy, OnlyTheSupervisorSetsTheActuatorMode) {
  for (const Grant& g : DefaultPolicy()) {
    EXPECT_EQ(g.MayPublish("amdtdc/actuator"), g.identity == "supervisor") << g.identity;
  }
  EXPECT_TRUE(GrantFor("plant").MaySubscribe("amdtdc/actuator"));
  // The supervisor is directed by operators, it does not direct services itself.
  EXPECT_FALSE(GrantFor("supervisor").MayPublish("amdtdc/directive"));
}

TEST(Policy, CtlOnlyPublishesDirectives) {
  EXPECT_EQ(GrantFor("ctl").publish, std::vector<std::string>{"amdtdc/directive"});
}

TEST(Policy, UnknownIdentityListsTheKnownOnes) {
  EXPECT_EQ(ErrorOf("actuator"),
            "unknown identity 'actuator': expected one of wind, plant, sensor, controller, "
            "controller-standby, supervisor, recorder, dashboard, launcher-HOST, ctl");
  EXPECT_EQ(ErrorOf("launcher-").substr(0, 29), "unknown identity 'launcher-':");
}

TEST(Policy, RejectsNamesThatAreNoFileNames) {
  EXPECT_EQ(ErrorOf("../sensor"), "identity name '../sensor' may only contain A-Z a-z 0-9 . _ -");
  EXPECT_EQ(ErrorOf(".hidden"), "identity name '.hidden' must not start with '.' or '-'");
  EXPECT_EQ(ErrorOf(""), "identity name '' must have 1 to 64 characters");
  EXPECT_FALSE(IdentityNameError("launcher-roof.site_1"));
}

TEST(Policy, ProtectionNamesRoundTrip) {
  for (Protection p : {Protection::kEncrypt, Protection::kSign}) {
    EXPECT_EQ(ParseProtection(ProtectionName(p)), p);
  }
  EXPECT_FALSE(ParseProtection("ENCRYPT"));
  EXPECT_FALSE(ParseProtection("none"));
}

TEST(Governance, DomainRuleRefusesUnauthenticatedAndEncryptsMetatraffic) {
  for (Protection loop : {Protection::kEncrypt, Protection::kSign}) {
    const std::string xml = GovernanceXml(loop);
    // Fast DDS 2.9 parses the elements of a domain rule in this order only.
    std::size_t at = Find(xml, "<domain_rule>");
    at = Find(xml, "<id_range>\n          <min>0</min>\n          <max>232</max>", at);
    at = Find(xml, "<allow_unauthenticated_participants>false<", at);
    at = Find(xml, "<enable_join_access_control>true<", at);
    at = Find(xml, "<discovery_protection_kind>ENCRYPT<", at);
    at = Find(xml, "<liveliness_protection_kind>ENCRYPT<", at);
    at = Find(xml, "<rtps_protection_kind>NONE<", at);
    Find(xml, "<topic_access_rules>", at);
  }
}

TEST(Governance, LoopTopicsTakeTheChosenProtectionBeforeTheCatchAll) {
  const std::string xml = GovernanceXml(Protection::kSign);
  std::size_t at = 0;
  for (const char* topic : {"amdtdc/plant_output", "amdtdc/measurement", "amdtdc/command"}) {
    at = Find(xml, std::string("<topic_expression>") + topic + "</topic_expression>", at);
    at = Find(xml, "<enable_discovery_protection>true<", at);
    at = Find(xml, "<enable_liveliness_protection>true<", at);
    at = Find(xml, "<enable_read_access_control>true<", at);
    at = Find(xml, "<enable_write_access_control>true<", at);
    at = Find(xml, "<metadata_protection_kind>SIGN<", at);
    at = Find(xml, "<data_protection_kind>NONE<", at);
  }
  at = Find(xml, "<topic_expression>amdtdc/*</topic_expression>", at);
  at = Find(xml, "<metadata_protection_kind>ENCRYPT<", at);
  Find(xml, "<data_protection_kind>ENCRYPT<", at);
  const std::string encrypt = GovernanceXml(Protection::kEncrypt);
  EXPECT_EQ(encrypt.find("SIGN"), std::string::npos);
  // The only NONE of the encrypt governance is the whole-message layer's.
  EXPECT_EQ(encrypt.find("_protection_kind>NONE<"),
            encrypt.find("<rtps_protection_kind>NONE<") + 5);
  EXPECT_EQ(encrypt.find("NONE", encrypt.find("<rtps_protection_kind>NONE<") + 30),
            std::string::npos);
}

TEST(Permissions, GrantsThePolicyToTheSubjectAndDeniesTheRest) {
  const Validity validity{system_clock::from_time_t(1767225600),   // 2026-01-01T00:00:00Z
                          system_clock::from_time_t(1830297600)};  // 2028-01-01T00:00:00Z
  const std::string xml =
      PermissionsXml("sensor", "CN=sensor,O=amdtdc", GrantFor("sensor"), validity);
  std::size_t at = Find(xml, "<grant name=\"sensor\">");
  at = Find(xml, "<subject_name>CN=sensor,O=amdtdc</subject_name>", at);
  at = Find(xml, "<not_before>2026-01-01T00:00:00</not_before>", at);
  at = Find(xml, "<not_after>2028-01-01T00:00:00</not_after>", at);
  at = Find(xml, "<allow_rule>", at);
  at = Find(xml, "<max>232</max>", at);
  at =
      Find(xml, "<publish>\n          <topics>\n            <topic>amdtdc/measurement</topic>", at);
  at = Find(xml, "<subscribe>\n          <topics>\n            <topic>amdtdc/plant_output</topic>",
            at);
  Find(xml, "</allow_rule>\n      <default>DENY</default>", at);
  EXPECT_EQ(xml.find("amdtdc/command"), std::string::npos);
}

}  // namespace
}  // namespace amdtdc::security
