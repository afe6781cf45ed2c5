#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "amdtdc/service/service.hpp"

namespace amdtdc::recorder {

/// SCHED_FIFO priority of the recorder's receiving and taking threads (main.cpp says why).
/// Realtime: below the loop services' 60, which are idle most of each period, so the recorder
/// keeps up without ever delaying them. Lockstep: equal to them, because there the loop runs
/// flat out and keeps both cores busy; at a lower priority the recorder went unscheduled for
/// 120 ms and its socket buffer overflowed (188 of 5000 samples lost). Equal FIFO priorities
/// never preempt each other: each waits only until the running thread blocks, which loop
/// threads do at every hop.
inline int RecorderPriority(service::Pacing p) { return p == service::Pacing::kLockstep ? 60 : 50; }

class Channel;

/// amdtdc-recorder: writes every sample of the loop topics (plant output, measurement,
/// command) and of status, heartbeat, event and directive into `DIR/<topic>.amdrec`
/// (docs/recording.md) and, when stopped, `DIR/index.json`.
///
/// It records from construction on (no START needed) and reports kStarting with "waiting for
/// writers of ..." until every loop topic has a writer, then kReady (kRunning once START has
/// been seen). It stops on SIGINT/SIGTERM or a STOP directive for "recorder" or "*", then takes
/// what is still arriving until the readers are quiet, writes and closes the files and the
/// index. Taking never waits for the disk: takers queue samples, one writer thread writes them.
class RecorderService {
 public:
  /// Creates DIR and the record files (throws InputError if DIR cannot be made, RecordError if a
  /// file cannot be written), then the readers on `participant`.
  RecorderService(const service::ServiceOptions& o, transport::Participant& participant,
                  service::Counters& counters);
  ~RecorderService();
  /// Records until stopped. Returns 0, or throws if writing failed (disk full).
  int Run();

 private:
  void TakeLoop(Channel& c);
  void TakeSupervision();
  void WriteLoop();
  std::string Unmatched() const;
  void WriteIndex() const;

  service::ServiceOptions options_;
  std::filesystem::path dir_;
  service::Counters& counters_;
  std::vector<std::unique_ptr<Channel>> loop_;         ///< plant output, measurement, command
  std::vector<std::unique_ptr<Channel>> supervision_;  ///< status, heartbeat, event, directive
  std::atomic<bool> started_{false};
  std::atomic<int> takers_running_{0};
  std::mutex error_mutex_;
  std::string write_error_;  ///< guarded by error_mutex_
};

}  // namespace amdtdc::recorder
