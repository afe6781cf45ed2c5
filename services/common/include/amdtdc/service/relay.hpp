#pragma once

#include <cmath>
#include <string>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"

namespace amdtdc::service {

/// Where a relay reads and writes, and whom it expects on each side (for "waiting for ...").
struct RelaySpec {
  const char* participant;  ///< e.g. "amdtdc-sensor"
  const char* in_topic;
  const char* out_topic;
  const char* in_peer;   ///< e.g. "a writer of plant outputs (plant)"
  const char* out_peer;  ///< e.g. "a reader of measurements (controller)"
  double period_s;
};

/// A loop service that answers every sample of one stream with one sample of another: the
/// sensor (plant output → measurement) and the controller (measurement → command). It waits
/// for START, then takes each input sample, calls `answer(in, out)` (which fills out and
/// returns false if the input was unusable, to be counted), publishes out, and counts missed
/// periods of the input and heap allocations of its steady state, until stopped (signal or
/// STOP directive). `Answer` must not allocate.
template <typename In, typename Out, typename Answer>
int RunRelay(const ServiceOptions& o, const RelaySpec& spec, Answer&& answer) {
  transport::Participant participant(ParticipantFor(o, spec.participant));
  auto input = participant.MakeReader<In>(spec.in_topic, LoopReaderProfile(o.pacing));
  auto output = participant.MakeWriter<Out>(spec.out_topic, LoopWriterProfile(o.pacing));
  auto directives = participant.MakeReader<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  Counters counters;
  HeartbeatPublisher heartbeat(participant, o.name, counters);
  auto unmatched = [&] {
    std::string missing;
    if (input->MatchedWriters() < 1) missing += std::string(spec.in_peer) + "; ";
    if (output->MatchedReaders() < 1) missing += std::string(spec.out_peer) + "; ";
    return missing;
  };
  if (!WaitForStart(*directives, o.name, counters, unmatched)) return 0;
  counters.state.store(transport::ServiceState::kRunning);

  DeadlineCounter deadline(std::llround(spec.period_s * 1e9));
  In in{};
  Out out{};
  AllocationMeter meter(counters);
  while (!StopRequested()) {
    counters.Alive(rt::MonotonicNs());
    if (!input->Wait(std::chrono::milliseconds(100))) {
      if (StopDirected(*directives, o.name)) break;
      counters.deadline_missed.store(deadline.Total(rt::MonotonicNs()), std::memory_order_relaxed);
      continue;
    }
    while (input->Take(in)) {
      deadline.OnSample(rt::MonotonicNs());
      counters.samples_in.fetch_add(1, std::memory_order_relaxed);
      if (!answer(in, out)) counters.rejected.fetch_add(1, std::memory_order_relaxed);
      out.t_publish_ns = rt::MonotonicNs();
      output->Write(out);
      counters.samples_out.fetch_add(1, std::memory_order_relaxed);
      counters.k.store(in.k, std::memory_order_relaxed);
      if (meter.Tick()) {
        counters.deadline_missed.store(deadline.closed(), std::memory_order_relaxed);
      }
    }
  }
  return 0;
}

}  // namespace amdtdc::service
