// amdtdc-rogue: a participant that tries to command the actuator, or to eavesdrop, on a site
// (tests/site/site_test.py secure).
//
//   amdtdc-rogue SITE HOST KEYSTORE|- IDENTITY SECONDS FORCE_N [actuator]
//
// Joins the site from HOST's address with IDENTITY from KEYSTORE ("-": no security at all).
// For SECONDS it answers every plant output it receives with a command of FORCE_N for that
// sample (the most convincing forgery: the right k, on time); receiving nothing, it sends one
// such command every period, blind, for k = 0, 1, 2, ... It counts what it received and sent.
// With `actuator` it also tries to trip the actuator past the supervisor: every 100 ms a latched
// SAFE actuator mode for the plant, on amdtdc/actuator and on amdtdc/directive, wherever it
// could make a writer.
// Prints one JSON line: {"participant": bool, "writer": bool, "outputs_received": N,
// "commands_sent": N, "actuator_writer": bool, "directive_writer": bool, "directives_sent": N,
// "error": "..."} as its last line (Fast DDS logs to stdout too). Exit 0 whatever it managed:
// the test judges.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/security/keystore.hpp"
#include "amdtdc/service/site_participant.hpp"
#include "amdtdc/site/site.hpp"

namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' ? ' ' : c);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace amdtdc;
  const bool actuator = argc == 8 && std::string(argv[7]) == "actuator";
  if (argc != 7 && !actuator) {
    std::fprintf(stderr,
                 "usage: amdtdc-rogue SITE HOST KEYSTORE|- IDENTITY SECONDS FORCE_N [actuator]\n");
    return 2;
  }
  const std::string keystore = argv[3], identity = argv[4];
  const double seconds = std::atof(argv[5]), force_n = std::atof(argv[6]);
  bool made_participant = false, made_writer = false;
  bool made_actuator = false, made_directive = false;
  long received = 0, sent = 0, directed = 0;
  std::string error;
  try {
    site::Site s = site::LoadSite(argv[1]);
    s.keystore = keystore == "-" ? std::filesystem::path() : std::filesystem::path(keystore);
    const transport::ParticipantOptions options = service::SiteParticipantOptions(
        s, site::RequireHost(s, argv[2]), "amdtdc-rogue-" + identity, identity);
    transport::Participant p(options);
    made_participant = true;
    std::unique_ptr<transport::Reader<transport::PlantOutputMsg>> outputs;
    std::unique_ptr<transport::Writer<transport::CommandMsg>> commands;
    // Each refused on its own (a valid identity without the grant may still use what it may).
    try {
      outputs = p.MakeReader<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                        transport::profile::kLoopReader);
    } catch (const std::exception& e) {
      error = e.what();
    }
    try {
      commands = p.MakeWriter<transport::CommandMsg>(transport::kCommandTopic,
                                                     transport::profile::kLoopWriter);
      made_writer = true;
    } catch (const std::exception& e) {
      error += (error.empty() ? "" : "; ") + std::string(e.what());
    }
    std::unique_ptr<transport::Writer<transport::DirectiveMsg>> to_actuator, to_services;
    auto directive_writer = [&](const char* topic, bool& made) {
      std::unique_ptr<transport::Writer<transport::DirectiveMsg>> w;
      try {
        w = p.MakeWriter<transport::DirectiveMsg>(topic, transport::profile::kDirectiveWriter);
        made = true;
      } catch (const std::exception& e) {
        error += (error.empty() ? "" : "; ") + std::string(e.what());
      }
      return w;
    };
    if (actuator) {
      to_actuator = directive_writer(transport::kActuatorTopic, made_actuator);
      to_services = directive_writer(transport::kDirectiveTopic, made_directive);
    }
    transport::DirectiveMsg trip;
    trip.kind = transport::DirectiveKind::kActuatorMode;
    trip.target = "plant";
    trip.mode = 3;  // SAFE
    trip.latched = true;
    trip.reason = "forged by amdtdc-rogue";
    std::int64_t next_trip = 0;
    const std::int64_t t0 = rt::MonotonicNs();
    const std::int64_t end = t0 + static_cast<std::int64_t>(seconds * 1e9);
    transport::PlantOutputMsg out;
    transport::CommandMsg c;
    c.force_n = force_n;
    auto send = [&](std::uint64_t k, std::int64_t t_plant_ns) {
      c.k = k;
      c.t_plant_ns = c.t_sensor_ns = t_plant_ns;
      c.t_publish_ns = rt::MonotonicNs();
      if (commands && commands->Write(c)) ++sent;
    };
    for (std::uint64_t blind_k = 0; rt::MonotonicNs() < end; ++blind_k) {
      if (actuator && rt::MonotonicNs() >= next_trip) {
        next_trip = rt::MonotonicNs() + 100'000'000;
        ++trip.seq;
        trip.t_ns = rt::MonotonicNs();
        for (auto* w : {to_actuator.get(), to_services.get()}) {
          if (w && w->Write(trip)) ++directed;
        }
      }
      if (outputs && outputs->Wait(std::chrono::milliseconds(1))) {
        while (outputs->Take(out)) {
          ++received;
          send(out.k, out.t_publish_ns);
        }
      } else {
        // Nothing to answer: forge commands blind, one per period, for every k in turn.
        rt::SleepUntilNs(t0 + static_cast<std::int64_t>(blind_k) * 1'000'000);
        send(blind_k, rt::MonotonicNs());
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::printf("{\"participant\": %s, \"writer\": %s, \"outputs_received\": %ld, "
              "\"commands_sent\": %ld, \"actuator_writer\": %s, \"directive_writer\": %s, "
              "\"directives_sent\": %ld, \"error\": \"%s\"}\n",
              made_participant ? "true" : "false", made_writer ? "true" : "false", received, sent,
              made_actuator ? "true" : "false", made_directive ? "true" : "false", directed,
              Escape(error).c_str());
  return 0;
}
