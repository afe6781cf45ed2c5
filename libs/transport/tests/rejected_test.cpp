// Malformed samples cannot be sent through Writer<Msg> (it refuses them), so this test writes
// them with a raw Fast DDS writer of the generated type, as a foreign or broken peer would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>
#include <thread>

#include "amdtdc/transport/participant.hpp"
#include "supervision.h"
#include "supervisionPubSubTypes.h"
#include "wind.h"
#include "windPubSubTypes.h"

namespace amdtdc::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using namespace std::chrono_literals;

/// A bare Fast DDS participant with one writer of the generated type T on `topic`.
template <typename PubSub>
class RawWriter {
 public:
  RawWriter(int domain, const std::string& topic, const char* profile) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    dds::DomainParticipantQos pq;
    EXPECT_EQ(factory->get_participant_qos_from_profile(profile::kParticipant, pq),
              ReturnCode_t::RETCODE_OK);
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(domain), pq);
    dds::TypeSupport type(new PubSub());
    type.register_type(participant_);
    dds::Topic* t = participant_->create_topic(topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    dds::Publisher* pub = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    dds::DataWriterQos wq;
    EXPECT_EQ(pub->get_datawriter_qos_from_profile(profile, wq), ReturnCode_t::RETCODE_OK);
    writer_ = pub->create_datawriter(t, wq);
  }
  ~RawWriter() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  dds::DataWriter& writer() { return *writer_; }
  int MatchedReaders() const {
    dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
};

template <typename W, typename R>
bool MatchedWithin(W& writer, R& reader, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (writer.MatchedReaders() < 1 || reader.MatchedWriters() < 1) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

template <typename Msg>
bool TakeWithin(Reader<Msg>& reader, Msg& out, std::chrono::milliseconds limit = 5s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (reader.Take(out)) return true;
    reader.Wait(50ms);
  }
  return false;
}

int Domain(int offset) {
  return 1 +
         static_cast<int>(
             (static_cast<unsigned>(getpid()) * 13u + 100u + static_cast<unsigned>(offset)) % 200u);
}

TEST(Reader, CountsAndSkipsAWindBlockOfTheWrongLength) {
  const int domain = Domain(1);
  const std::string topic = std::string(kWindTopic) + "/test-" + std::to_string(getpid());
  Participant sub({domain, "test-sub", {}});  // loads the profiles the raw writer uses
  auto reader = sub.MakeReader<WindBlockMsg>(topic, profile::kWindReader);
  RawWriter<idl::WindBlockPubSubType> raw(domain, topic, profile::kWindWriter);
  ASSERT_TRUE(MatchedWithin(raw, *reader));

  idl::WindBlock bad;
  bad.first_k(0);
  bad.count(3);
  bad.columns(2);
  bad.forces_n({1.0, 2.0, 3.0});  // 3 values for 3 steps x 2 columns
  ASSERT_TRUE(raw.writer().write(&bad));
  idl::WindBlock good = bad;
  good.first_k(3);
  good.forces_n({1.0, 2.0, 3.0, 4.0, 5.0, 6.0});
  ASSERT_TRUE(raw.writer().write(&good));

  WindBlockMsg got;
  ASSERT_TRUE(TakeWithin(*reader, got));
  EXPECT_EQ(got.first_k, 3u);  // the malformed block was skipped
  EXPECT_EQ(reader->rejected(), 1u);
}

TEST(Reader, CountsAndSkipsAHeartbeatWithAnUnknownState) {
  const int domain = Domain(2);
  const std::string topic = std::string(kHeartbeatTopic) + "/test-" + std::to_string(getpid());
  Participant sub({domain, "test-sub", {}});
  auto reader = sub.MakeReader<HeartbeatMsg>(topic, profile::kStatusReader);
  RawWriter<idl::HeartbeatPubSubType> raw(domain, topic, profile::kStatusWriter);
  ASSERT_TRUE(MatchedWithin(raw, *reader));

  idl::Heartbeat bad;
  bad.service("plant");
  bad.state(200);
  ASSERT_TRUE(raw.writer().write(&bad));
  idl::Heartbeat good;
  good.service("sensor");
  good.state(2);
  ASSERT_TRUE(raw.writer().write(&good));

  // Keyed topic: Take() goes instance by instance, not in write order, so drain both.
  HeartbeatMsg got;
  std::string taken;
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (reader->rejected() < 1 && std::chrono::steady_clock::now() < end) {
    while (reader->Take(got)) taken += got.service + ";";
    reader->Wait(50ms);
  }
  while (reader->Take(got)) taken += got.service + ";";
  EXPECT_EQ(taken, "sensor;");
  EXPECT_EQ(reader->rejected(), 1u);
}

}  // namespace
}  // namespace amdtdc::transport
