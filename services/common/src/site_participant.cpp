#include "amdtdc/service/site_participant.hpp"

#include "amdtdc/security/keystore.hpp"

namespace amdtdc::service {

transport::ParticipantOptions SiteParticipantOptions(const site::Site& site, const site::Host& host,
                                                     const std::string& participant,
                                                     const std::string& identity,
                                                     const std::string& qos_file) {
  site::RequireLocalAddress(site, host);
  transport::ParticipantOptions p{site.domain, participant, qos_file};
  p.network.peers = site.Addresses();
  p.network.bind_address = host.address;
  p.network.lease_s = kSiteLeaseS;
  if (!site.keystore.empty()) {
    p.security.properties = security::SecurityProperties(site.keystore, identity);
  }
  return p;
}

}  // namespace amdtdc::service
