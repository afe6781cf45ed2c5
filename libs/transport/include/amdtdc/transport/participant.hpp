#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "amdtdc/transport/messages.hpp"

namespace amdtdc::transport {

/// A DDS entity could not be created or the QoS profiles could not be loaded. The message
/// names the entity, the topic or profile and the likely fix.
class TransportError : public std::runtime_error {
 public:
  explicit TransportError(const std::string& m) : std::runtime_error(m) {}
};

/// QoS profile names of deploy/qos/amdtdc_qos.xml, one per topic role.
namespace profile {
inline constexpr const char* kParticipant = "amdtdc_participant";
inline constexpr const char* kLoopWriter = "loop_writer";  ///< realtime: plant output, measurement, command
inline constexpr const char* kLoopReader = "loop_reader";
/// Lockstep pacing: the same topics, reliable (the plant waits for every command).
inline constexpr const char* kLoopWriterLockstep = "loop_writer_lockstep";
inline constexpr const char* kLoopReaderLockstep = "loop_reader_lockstep";
inline constexpr const char* kMonitorReader = "monitor_reader";  ///< dashboards, launcher: never push back
/// Every loop sample, never push back: the recorder, the dashboard (a deep best-effort history).
inline constexpr const char* kRecorderLoopReader = "recorder_loop_reader";
inline constexpr const char* kWindWriter = "wind_writer";
inline constexpr const char* kWindReader = "wind_reader";
inline constexpr const char* kStatusWriter = "status_writer";  ///< heartbeat, status: TRANSIENT_LOCAL
inline constexpr const char* kStatusReader = "status_reader";
inline constexpr const char* kDirectiveWriter = "directive_writer";
inline constexpr const char* kDirectiveReader = "directive_reader";
inline constexpr const char* kEventWriter = "event_writer";  ///< alarms, transitions, faults: reliable
inline constexpr const char* kEventReader = "event_reader";
}  // namespace profile

/// Discovery and traffic between hosts (a site, docs/deploy.md). Empty: the QoS file's
/// settings (UDPv4 on every interface, multicast discovery), for one host.
struct NetworkOptions {
  /// Every host's IPv4 address: discovery is sent to these by unicast, never by multicast.
  std::vector<std::string> peers;
  /// This host's address: the only interface DDS binds to and announces.
  std::string bind_address;
  /// Participant lease: a host that stops announcing is dropped after this long (the
  /// announcements come four times per lease). 0: the QoS file's.
  double lease_s = 0.0;
  bool empty() const { return peers.empty() && bind_address.empty(); }
};

/// DDS Security (docs/security.md): the Fast DDS properties of one identity
/// (dds.sec.auth.*, dds.sec.access.*, dds.sec.crypto.*), e.g. from security::SecurityProperties.
/// Empty: unsecured. A participant given them checks, once created, that they are in effect
/// (Fast DDS silently ignores security settings that are loaded in the wrong order) and
/// refuses to run otherwise.
struct SecurityOptions {
  std::vector<std::pair<std::string, std::string>> properties;
  bool empty() const { return properties.empty(); }
};

struct ParticipantOptions {
  ParticipantOptions(int domain_id = 0, std::string participant_name = {},
                     std::filesystem::path qos = {})
      : domain(domain_id), name(std::move(participant_name)), qos_file(std::move(qos)) {}
  int domain = 0;
  std::string name;  ///< participant name, e.g. "amdtdc-plant"
  /// XML profiles file; empty: $AMDTDC_QOS_FILE, else deploy/qos/amdtdc_qos.xml found next to
  /// the executable (build/bin/../../deploy/qos) or in the source tree.
  /// Fast DDS keeps loaded profiles per process: a later file may add profile names but not
  /// redefine loaded ones (loading it then throws).
  std::filesystem::path qos_file;
  NetworkOptions network;
  SecurityOptions security;
};

/// The default QoS file (see ParticipantOptions::qos_file).
std::filesystem::path DefaultQosFile();

template <typename Msg>
class Writer;
template <typename Msg>
class Reader;

/// One DDS DomainParticipant with its publisher and subscriber. Deleting it deletes every
/// entity it made (writers and readers must be destroyed first; they hold a reference).
/// Not copyable. Throws TransportError on failure.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// Writer on `topic` with the named data-writer profile. Msg is one of messages.hpp.
  template <typename Msg>
  std::unique_ptr<Writer<Msg>> MakeWriter(const std::string& topic, const std::string& profile);
  /// Reader on `topic` with the named data-reader profile.
  template <typename Msg>
  std::unique_ptr<Reader<Msg>> MakeReader(const std::string& topic, const std::string& profile);

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// A typed data writer. Write() never blocks the caller for long: loop and status profiles
/// are KEEP_LAST (see the QoS file); it returns false if the middleware refused the sample.
/// Write() is thread-safe.
template <typename Msg>
class Writer {
 public:
  ~Writer();
  /// Also returns false, sending nothing, for a malformed message (the checks under which a
  /// reader would reject it: a wind block whose forces_n is not count × columns, plant-state
  /// vectors of unequal length, an enum out of range, a heartbeat without a service name).
  bool Write(const Msg& msg);
  int MatchedReaders() const;
  /// Reliable writers: waits until every matched reader has acknowledged every sample written,
  /// or `timeout` passed; true if they all did. For a last sample that must arrive before the
  /// participant goes (deleting it discards what is unacknowledged). Best effort: true at once.
  bool WaitForAcknowledgments(std::chrono::nanoseconds timeout);
  /// Offered-deadline misses as Fast DDS reports them (over-counts in 2.9 at 1 ms; services
  /// count their own from sample numbers and the clock). The shipped loop writer profiles
  /// offer 2 ms, two control periods (deploy/qos/amdtdc_qos.xml says why not 1 ms).
  std::uint64_t DdsDeadlineMisses() const;

  struct Impl;
  explicit Writer(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

/// A typed data reader. Take() is non-blocking; Wait() sleeps until data is available, the
/// timeout passes or Interrupt() is called, without spinning.
template <typename Msg>
class Reader {
 public:
  ~Reader();
  /// Takes the oldest unread sample into out. Returns false if there is none. Samples that
  /// fail conversion (e.g. a sequence of the wrong length) are counted in rejected() and
  /// skipped. Thread-safe. A KEEP_LAST reader that falls more than its depth behind loses the
  /// oldest samples silently (not in lost()): count gaps in k.
  bool Take(Msg& out);
  /// Returns true when data may be available, false on timeout or interrupt. Returns true at
  /// once while untaken samples remain, so the usual loop is Wait, then Take until false.
  /// One thread waits on a reader at a time.
  bool Wait(std::chrono::nanoseconds timeout);
  /// Wakes a thread blocked in Wait() (safe from a signal-handling thread, not from a signal
  /// handler itself). Each Interrupt() makes one Wait() return false: the one blocked now, or
  /// else the next one.
  void Interrupt();
  int MatchedWriters() const;
  std::uint64_t rejected() const;
  /// Samples DDS reported lost (sample_lost status).
  std::uint64_t lost() const;

  struct Impl;
  explicit Reader(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace amdtdc::transport
