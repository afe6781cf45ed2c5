// Writer<Msg>, Reader<Msg> and Participant::MakeWriter/MakeReader, explicitly instantiated
// below for every message of messages.hpp: the public headers stay free of DDS types.

#include <fastdds/rtps/common/Time_t.h>

#include <atomic>
#include <chrono>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/core/status/BaseStatus.hpp>
#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <mutex>
#include <type_traits>

#include "amdtdc/transport/participant.hpp"
#include "convert.hpp"
#include "fault_layer.hpp"
#include "participant_impl.hpp"

namespace amdtdc::transport {
namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Longer waits are treated as "forever" (Duration_t counts seconds in 32 bits).
constexpr std::chrono::hours kForever{24 * 365};

Duration_t ToDuration(std::chrono::nanoseconds t) {
  if (t <= std::chrono::nanoseconds::zero()) return Duration_t(0, 0);
  if (t >= kForever) return eprosima::fastrtps::c_TimeInfinite;
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(t);
  return Duration_t(static_cast<std::int32_t>(s.count()),
                    static_cast<std::uint32_t>((t - s).count()));
}

std::string ProfileNotFound(const char* kind, const std::string& profile, const std::string& topic,
                            const Participant::Impl& p) {
  return std::string("QoS profile '") + profile + "' not found in " + p.qos_file.string() + " (" +
         kind + " for topic '" + topic + "' of " + p.Describe() +
         "): check the profile name (amdtdc/transport/participant.hpp) and AMDTDC_QOS_FILE";
}

std::string NotCreated(const char* kind, const std::string& profile, const std::string& topic,
                       const Participant::Impl& p) {
  const std::string why =
      p.secured ? ": this participant's permissions may not allow it on this topic (amdtdc keys "
                  "issue grants each identity its topics; docs/security.md), or the profile has "
                  "inconsistent history and resource limits (Fast DDS logged why)"
                : ": check the profile for inconsistent history and resource limits (Fast DDS "
                  "logged why)";
  return std::string("DDS ") + kind + " for topic '" + topic + "' of " + p.Describe() +
         " could not be created with QoS profile '" + profile + "' of " + p.qos_file.string() +
         why;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

template <typename Msg>
struct Writer<Msg>::Impl {
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* writer = nullptr;
  std::mutex mutex;  // guards sample and faults: Write() may be called from several threads
  typename internal::IdlOf<Msg>::Type sample;
  internal::WriterFaults<Msg> faults;

  ~Impl() {
    faults.Stop();  // first: its delay thread writes with the DataWriter
    if (writer != nullptr) publisher->delete_datawriter(writer);
  }
};

namespace {

/// Fault path of a measurement writer: sensor faults change or withhold the sample.
bool WriteMeasurementWithFaults(Writer<MeasurementMsg>::Impl& w, const MeasurementMsg& msg) {
  std::lock_guard<std::mutex> lock(w.mutex);
  MeasurementMsg sent = msg;
  if (!w.faults.sensor.Apply(sent)) return true;  // a dropout looks like a sent sample
  if (!internal::ToIdl(sent, w.sample) || !w.writer->write(&w.sample)) return false;
  w.faults.sensor.Sent(sent);
  return true;
}

/// Fault path of a command writer: drop, corrupt after the CRC, or hand to the delay thread.
bool WriteCommandWithFaults(Writer<CommandMsg>::Impl& w, const CommandMsg& msg) {
  const auto called = std::chrono::steady_clock::now();
  const internal::CommandPlan plan = internal::PlanCommand(msg);
  if (plan.drop) return true;
  std::lock_guard<std::mutex> lock(w.mutex);
  if (!internal::ToIdl(msg, w.sample)) return false;
  if (plan.corrupt) internal::CorruptCommand(w.sample);
  if (plan.delay == std::chrono::nanoseconds::zero()) return w.writer->write(&w.sample);
  if (!w.faults.delay.started()) {
    w.faults.delay.Start([&w](idl::Command& sample) {
      std::lock_guard<std::mutex> send_lock(w.mutex);
      w.writer->write(&sample);
    });
  }
  w.faults.delay.Push(called + plan.delay, w.sample);
  return true;
}

}  // namespace

template <typename Msg>
Writer<Msg>::Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

template <typename Msg>
Writer<Msg>::~Writer() = default;

template <typename Msg>
bool Writer<Msg>::Write(const Msg& msg) {
  if (!internal::FaultsOff()) [[unlikely]] {
    if constexpr (std::is_same_v<Msg, MeasurementMsg>) {
      return WriteMeasurementWithFaults(*impl_, msg);
    } else if constexpr (std::is_same_v<Msg, CommandMsg>) {
      return WriteCommandWithFaults(*impl_, msg);
    } else {
      internal::CheckFaults();  // other messages pass untouched, but a bad config is loud
    }
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!internal::ToIdl(msg, impl_->sample)) return false;
  return impl_->writer->write(&impl_->sample);
}

template <typename Msg>
int Writer<Msg>::MatchedReaders() const {
  dds::PublicationMatchedStatus status;
  if (impl_->writer->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK) return 0;
  return status.current_count;
}

template <typename Msg>
bool Writer<Msg>::WaitForAcknowledgments(std::chrono::nanoseconds timeout) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const eprosima::fastrtps::Duration_t max_wait(
      static_cast<std::int32_t>(s.count()), static_cast<std::uint32_t>((timeout - s).count()));
  return impl_->writer->wait_for_acknowledgments(max_wait) == ReturnCode_t::RETCODE_OK;
}

template <typename Msg>
std::uint64_t Writer<Msg>::DdsDeadlineMisses() const {
  dds::OfferedDeadlineMissedStatus status;
  if (impl_->writer->get_offered_deadline_missed_status(status) != ReturnCode_t::RETCODE_OK) {
    return 0;
  }
  return status.total_count;
}

template <typename Msg>
std::unique_ptr<Writer<Msg>> Participant::MakeWriter(const std::string& topic,
                                                     const std::string& profile) {
  Impl& p = *impl_;
  dds::DataWriterQos qos;
  if (p.publisher->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw TransportError(ProfileNotFound("writer", profile, topic, p));
  }
  dds::Topic* t = p.TopicFor(topic, dds::TypeSupport(new typename internal::IdlOf<Msg>::PubSub()));
  auto impl = std::make_unique<typename Writer<Msg>::Impl>();
  impl->publisher = p.publisher;
  impl->writer = p.publisher->create_datawriter(t, qos);
  if (impl->writer == nullptr) throw TransportError(NotCreated("writer", profile, topic, p));
  return std::make_unique<Writer<Msg>>(std::move(impl));
}

// ---------------------------------------------------------------------------------------------
// Reader

template <typename Msg>
struct Reader<Msg>::Impl {
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  dds::WaitSet waitset;
  dds::GuardCondition interrupt;
  std::mutex mutex;  // guards sample and info: Take() may be called from several threads
  typename internal::IdlOf<Msg>::Type sample;
  dds::SampleInfo info;
  dds::ConditionSeq active;  // reused by Wait(): the wait itself must not allocate
  std::atomic<std::uint64_t> rejected{0};

  ~Impl() {
    if (reader == nullptr) return;
    waitset.detach_condition(reader->get_statuscondition());
    waitset.detach_condition(interrupt);
    subscriber->delete_datareader(reader);
  }
};

template <typename Msg>
Reader<Msg>::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

template <typename Msg>
Reader<Msg>::~Reader() = default;

template <typename Msg>
bool Reader<Msg>::Take(Msg& out) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  while (impl_->reader->take_next_sample(&impl_->sample, &impl_->info) ==
         ReturnCode_t::RETCODE_OK) {
    // Instance state changes (a disposed or unregistered heartbeat key) carry no data.
    if (!impl_->info.valid_data) continue;
    if (internal::FromIdl(impl_->sample, out)) return true;
    impl_->rejected.fetch_add(1, std::memory_order_relaxed);
  }
  return false;
}

template <typename Msg>
bool Reader<Msg>::Wait(std::chrono::nanoseconds timeout) {
  Impl& r = *impl_;
  // An Interrupt() is consumed by the one Wait() it wakes (or the next one, if none waits).
  if (r.interrupt.get_trigger_value()) {
    r.interrupt.set_trigger_value(false);
    return false;
  }
  // take_next_sample clears DATA_AVAILABLE even when samples remain; do not sleep on them.
  if (r.reader->get_unread_count() > 0) return true;
  if (r.waitset.wait(r.active, ToDuration(timeout)) != ReturnCode_t::RETCODE_OK) return false;
  if (r.interrupt.get_trigger_value()) {
    r.interrupt.set_trigger_value(false);
    return false;
  }
  return true;
}

template <typename Msg>
void Reader<Msg>::Interrupt() {
  impl_->interrupt.set_trigger_value(true);
}

template <typename Msg>
int Reader<Msg>::MatchedWriters() const {
  dds::SubscriptionMatchedStatus status;
  if (impl_->reader->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK) {
    return 0;
  }
  return status.current_count;
}

template <typename Msg>
std::uint64_t Reader<Msg>::rejected() const {
  return impl_->rejected.load(std::memory_order_relaxed);
}

template <typename Msg>
std::uint64_t Reader<Msg>::lost() const {
  dds::SampleLostStatus status;
  if (impl_->reader->get_sample_lost_status(status) != ReturnCode_t::RETCODE_OK) return 0;
  return static_cast<std::uint64_t>(status.total_count);
}

template <typename Msg>
std::unique_ptr<Reader<Msg>> Participant::MakeReader(const std::string& topic,
                                                     const std::string& profile) {
  Impl& p = *impl_;
  dds::DataReaderQos qos;
  if (p.subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw TransportError(ProfileNotFound("reader", profile, topic, p));
  }
  dds::Topic* t = p.TopicFor(topic, dds::TypeSupport(new typename internal::IdlOf<Msg>::PubSub()));
  auto impl = std::make_unique<typename Reader<Msg>::Impl>();
  impl->subscriber = p.subscriber;
  impl->reader = p.subscriber->create_datareader(t, qos);
  if (impl->reader == nullptr) throw TransportError(NotCreated("reader", profile, topic, p));
  // Only DATA_AVAILABLE wakes Wait(): any other status (matched, lost, ...) would stay
  // triggered until read and turn Wait() into a spin.
  dds::StatusCondition& data = impl->reader->get_statuscondition();
  data.set_enabled_statuses(dds::StatusMask::data_available());
  if (impl->waitset.attach_condition(data) != ReturnCode_t::RETCODE_OK ||
      impl->waitset.attach_condition(impl->interrupt) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("wait set of the reader for topic '" + topic + "' of " + p.Describe() +
                         " could not be set up");
  }
  impl->active.reserve(2);  // both conditions: Wait() never grows it
  return std::make_unique<Reader<Msg>>(std::move(impl));
}

// ---------------------------------------------------------------------------------------------

#define AMDTDC_TRANSPORT_INSTANTIATE(Msg)                                                 \
  template class Writer<Msg>;                                                             \
  template class Reader<Msg>;                                                             \
  template std::unique_ptr<Writer<Msg>> Participant::MakeWriter<Msg>(const std::string&,  \
                                                                     const std::string&); \
  template std::unique_ptr<Reader<Msg>> Participant::MakeReader<Msg>(const std::string&,  \
                                                                     const std::string&);

AMDTDC_TRANSPORT_INSTANTIATE(WindBlockMsg)
AMDTDC_TRANSPORT_INSTANTIATE(PlantOutputMsg)
AMDTDC_TRANSPORT_INSTANTIATE(MeasurementMsg)
AMDTDC_TRANSPORT_INSTANTIATE(CommandMsg)
AMDTDC_TRANSPORT_INSTANTIATE(PlantStateMsg)
AMDTDC_TRANSPORT_INSTANTIATE(HeartbeatMsg)
AMDTDC_TRANSPORT_INSTANTIATE(StatusMsg)
AMDTDC_TRANSPORT_INSTANTIATE(DirectiveMsg)
AMDTDC_TRANSPORT_INSTANTIATE(EventMsg)

#undef AMDTDC_TRANSPORT_INSTANTIATE

}  // namespace amdtdc::transport
