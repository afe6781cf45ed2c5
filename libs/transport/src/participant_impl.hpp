#pragma once

// Participant::Impl, shared by participant.cpp and endpoints.cpp. Private to libs/transport.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>

#include "amdtdc/transport/participant.hpp"

namespace amdtdc::transport {

struct Participant::Impl {
  std::filesystem::path qos_file;
  bool secured = false;  ///< created with DDS Security properties
  std::string name;
  int domain = 0;
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;

  /// The topic named `topic`, created on first use with `type` (registered once per type).
  /// Throws TransportError if the topic exists with another type or cannot be created.
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& topic,
                                          eprosima::fastdds::dds::TypeSupport type);

  /// "participant 'amdtdc-plant' (domain 7)", for error messages.
  std::string Describe() const;

  ~Impl();

 private:
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace amdtdc::transport
