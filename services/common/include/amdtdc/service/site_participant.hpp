#pragma once

#include <string>

#include "amdtdc/site/site.hpp"
#include "amdtdc/transport/participant.hpp"

namespace amdtdc::service {

/// A site's participant lease: a host that stops announcing is dropped after about 1 s (the
/// services' own watchdogs on the loop's samples stay the fast path).
inline constexpr double kSiteLeaseS = 1.0;

/// The options of DDS participant `participant` ("amdtdc-plant") of a process on `host` of
/// `site`: the site's domain, discovery by unicast to every host's address (no multicast),
/// traffic bound to the host's address, which must be this machine's (InputError otherwise),
/// a kSiteLeaseS lease; and, if the site is secured, the Fast DDS security properties of
/// `identity` ("plant", "launcher-roof", "ctl") from its keystore.
transport::ParticipantOptions SiteParticipantOptions(const site::Site& site, const site::Host& host,
                                                     const std::string& participant,
                                                     const std::string& identity,
                                                     const std::string& qos_file = {});

}  // namespace amdtdc::service
