#include "divnav/dds/participant.hpp"

#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/log_sink.hpp"

namespace divnav::dds {

Expected<Domain> Domain::create(dds_domainid_t domain_id, const std::string& config_xml) {
  installRateLimitedCycloneLog();
  const dds_entity_t handle = dds_create_domain(domain_id, config_xml.c_str());
  if (handle < 0) {
    return statusFromDds(handle, "dds_create_domain(" + std::to_string(domain_id) + ")");
  }
  return Domain(handle, domain_id);
}

Expected<Participant> Participant::create(dds_domainid_t domain_id, const dds_qos_t* qos,
                                          const dds_listener_t* listener) {
  installRateLimitedCycloneLog();
  const dds_entity_t handle = dds_create_participant(domain_id, qos, listener);
  if (handle < 0) return statusFromDds(handle, "dds_create_participant");
  return Participant(handle);
}

}  // namespace divnav::dds
