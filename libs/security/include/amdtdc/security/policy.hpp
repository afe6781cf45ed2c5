#pragma once

// Who may publish and subscribe which amdtdc topic, and the two XML documents of Fast DDS's
// builtin Access-Control-Permissions plugin that carry it: the governance (how each topic is
// protected, one per keystore) and the permissions (what one identity may do, one per
// enclave), in the OMG DDS Security 1.1 schema as Fast DDS 2.9 parses it (docs/security.md).
// Pure text: no files, no OpenSSL, no DDS.

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amdtdc::security {

/// Every amdtdc DDS topic, exact names (libs/transport's messages.hpp). amdtdc/host_report
/// carries the per-host launchers' end-of-run reports to the coordinating launcher of a site;
/// amdtdc/actuator the supervisor's actuator modes to the plant.
inline constexpr const char* kTopics[] = {
    "amdtdc/plant_output", "amdtdc/measurement", "amdtdc/command", "amdtdc/wind",
    "amdtdc/status",       "amdtdc/heartbeat",   "amdtdc/event",   "amdtdc/directive",
    "amdtdc/plant_state",  "amdtdc/host_report", "amdtdc/actuator"};

/// The topics of the 1 kHz loop (plant -> sensor -> controller -> plant), whose protection is
/// chosen per keystore (`--protection`); every other amdtdc topic is always encrypted.
inline constexpr const char* kLoopTopics[] = {"amdtdc/plant_output", "amdtdc/measurement",
                                              "amdtdc/command"};

/// The domain ids the governance and permissions cover: every id `amdtdc launch --domain`
/// accepts.
inline constexpr int kMinDomain = 0;
inline constexpr int kMaxDomain = 232;

/// How the loop topics are protected: kEncrypt (AES-GCM: samples and their submessages
/// encrypted and authenticated) or kSign (AES-GMAC over each submessage, which carries the
/// sample: authenticated, not encrypted at that level — but see GovernanceXml on RTPS
/// protection).
enum class Protection { kEncrypt, kSign };

/// "encrypt" or "sign" (as the CLI's --protection takes them).
const char* ProtectionName(Protection protection);
/// The protection named `text` (as ProtectionName writes it), nullopt for anything else.
std::optional<Protection> ParseProtection(std::string_view text);

/// What one identity may do. Topics are exact DDS topic names from kTopics.
struct Grant {
  std::string identity;                ///< "controller", "launcher-roof", ...
  std::vector<std::string> publish;    ///< topics it may create writers on
  std::vector<std::string> subscribe;  ///< topics it may create readers on

  bool MayPublish(std::string_view topic) const;
  bool MaySubscribe(std::string_view topic) const;
};

/// The identity name of the per-host launcher (`amdtdc launch`) on `host`: "launcher-HOST".
std::string LauncherIdentity(std::string_view host);

/// The default policy: one grant per kind of identity, in the table's order (policy.cpp). The
/// per-host launcher appears once, as identity "launcher-HOST".
const std::vector<Grant>& DefaultPolicy();

/// The grant of identity `name` under DefaultPolicy(): a service name ("sensor"), "ctl", or
/// "launcher-HOST" for any HOST of 1-64 characters [A-Za-z0-9._-]. Throws InputError naming
/// `name` and listing the known identities.
Grant GrantFor(const std::string& name);

/// Why `name` cannot name an identity (it becomes a file name and a certificate's CN: 1-64
/// characters of [A-Za-z0-9._-], not starting with '.' or '-'), or nullopt if it can.
std::optional<std::string> IdentityNameError(std::string_view name);

/// The governance document for every domain kMinDomain..kMaxDomain:
/// allow_unauthenticated_participants false, enable_join_access_control true; discovery,
/// liveliness and RTPS protection ENCRYPT whatever `loop` is; one topic rule per loop topic,
/// then `amdtdc/*` with metadata and data protection ENCRYPT. Every topic rule enables
/// discovery and liveliness protection and read and write access control. A topic that
/// matches no rule (any non-amdtdc topic) cannot be used at all.
///
/// Loop topic rules: kEncrypt gives metadata and data protection ENCRYPT; kSign gives metadata
/// protection SIGN and data protection NONE (the submessage MAC covers the sample; Fast DDS
/// 2.9.1's payload-level SIGN fails on samples whose size is not a multiple of 4, such as
/// amdtdc/plant_output's: see policy.cpp).
///
/// Note: with rtps_protection_kind ENCRYPT every RTPS message is also encrypted as a whole, so
/// under kSign loop samples are still not readable on the wire; kSign only drops the
/// per-submessage and per-sample encryption.
std::string GovernanceXml(Protection loop);

/// When a permissions grant is valid. Written as "YYYY-MM-DDTHH:MM:SS" in UTC; Fast DDS 2.9
/// reads these with mktime, i.e. as the host's local time.
struct Validity {
  std::chrono::system_clock::time_point not_before;
  std::chrono::system_clock::time_point not_after;
};

/// The permissions document of `identity`: one grant named after it for certificate subject
/// `subject_name`, one allow rule for every domain kMinDomain..kMaxDomain with `grant`'s
/// publish and subscribe topics, default DENY.
///
/// `subject_name` must be the certificate subject as Fast DDS 2.9 compares it: OpenSSL's
/// RFC 2253 form (X509_NAME_print_ex with XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB), most
/// specific first, e.g. "CN=controller,O=amdtdc" (keystore.hpp's SubjectName()).
std::string PermissionsXml(const std::string& identity, const std::string& subject_name,
                           const Grant& grant, const Validity& validity);

}  // namespace amdtdc::security
