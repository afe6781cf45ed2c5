#include "amdtdc/service/service.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <limits>
#include <cmath>
#include <csignal>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/site_participant.hpp"

namespace amdtdc::service {
namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

std::string g_site_host;  // the site's name for this host, once ParseOptions has seen --host

std::string HostName() {
  if (!g_site_host.empty()) return g_site_host;
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "unknown";
  return name;
}

}  // namespace

int ParseOptions(int argc, char** argv, ServiceOptions& o) {
  CLI::App app{"amdtdc-" + o.name + ": the " + o.name + " service of amdtdc"};
  app.add_option("--config", o.config, "scenario file (YAML), the one amdtdc simulate takes")
      ->required();
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--set", o.sets, "override a scenario key, e.g. --set controller.bhat_over_b=1");
  std::string mode = "realtime";
  app.add_option("--mode", mode, "pacing: realtime or lockstep")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  auto* duration =
      app.add_option("--duration", o.duration_s, "seconds to run (default: sim.duration_s)")
          ->check(CLI::PositiveNumber);
  app.add_flag("--forever", o.forever,
               "run until stopped (SIGTERM or a STOP directive), realtime only: an installed "
               "site's services (amdtdc site install)")
      ->excludes(duration);
  app.add_option("--out", o.out, "folder for the service's record");
  app.add_flag("--allow-unstable", o.allow_unstable, "allow b̂ ≤ b/2 (stability studies)");
  app.add_option("--qos", o.qos_file, "QoS profiles file (default deploy/qos/amdtdc_qos.xml)");
  app.add_option("--role", o.role, "controller: primary or standby (hot standby)")
      ->check(CLI::IsMember({"primary", "standby"}));
  app.add_flag("--armed", o.armed, "plant: the actuator starts ACTIVE at START (else STANDBY)");
  auto* site = app.add_option("--site", o.site, "site file: run as one host of a deployment");
  app.add_option("--host", o.host, "this host's name in the site file")->needs(site);
  site->needs("--host");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  g_site_host = o.host;
  o.pacing = mode == "lockstep" ? Pacing::kLockstep : Pacing::kRealtime;
  if (o.forever && o.pacing == Pacing::kLockstep) {
    std::fprintf(stderr, "amdtdc-%s: error: --forever needs --mode realtime (a lockstep run is "
                         "a study of a given duration)\n", o.name.c_str());
    return 2;
  }
  return -1;
}

std::uint64_t StepsToRun(const ServiceOptions& o, double dt_s, std::int64_t scenario_steps) {
  if (o.forever) return kForeverSteps;
  return o.duration_s > 0 ? static_cast<std::uint64_t>(std::llround(o.duration_s / dt_s))
                          : static_cast<std::uint64_t>(scenario_steps);
}

transport::ParticipantOptions ParticipantFor(const ServiceOptions& o,
                                             const std::string& participant) {
  if (o.site.empty()) return {o.domain, participant, o.qos_file};
  const site::Site s = site::LoadSite(o.site);
  return SiteParticipantOptions(s, site::RequireHost(s, o.host), participant, o.name, o.qos_file);
}

config::Scenario LoadScenario(const ServiceOptions& o) {
  std::vector<config::Override> overrides;
  for (const std::string& s : o.sets) overrides.push_back(config::ParseOverride(s));
  return config::LoadScenario(o.config, overrides);
}

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool StopRequested() { return g_stop.load(std::memory_order_relaxed); }
void RequestStop() { g_stop.store(true); }

void Counters::SetDetail(const std::string& d) {
  std::lock_guard<std::mutex> lock(detail_mutex);
  if (detail.capacity() < 512) detail.reserve(512);  // once: later details reuse the room
  detail = d;
}

SystemdNotice::SystemdNotice()
    : socket_(systemd::NotifySocket::FromEnvironment()),
      notifier_(socket_ ? systemd::WatchdogIntervalNs() : 0) {}

void SystemdNotice::Tick(std::int64_t now_ns, bool ready, std::int64_t alive_ns,
                         std::string_view status) {
  if (!socket_) return;
  const std::string message = notifier_.Tick(now_ns, ready, alive_ns, status);
  if (!message.empty()) socket_->Send(message);
}

void SystemdNotice::Stopping() {
  if (socket_) socket_->Send("STOPPING=1");
}

HeartbeatPublisher::HeartbeatPublisher(transport::Participant& p, std::string service,
                                       Counters& counters, std::chrono::milliseconds period)
    : writer_(p.MakeWriter<transport::HeartbeatMsg>(transport::kHeartbeatTopic,
                                                    transport::profile::kStatusWriter)),
      service_(std::move(service)),
      host_(HostName()),
      counters_(counters),
      period_(period),
      thread_([this] { Run(); }) {}

HeartbeatPublisher::~HeartbeatPublisher() {
  stop_.store(true);
  thread_.join();
  systemd_.Stopping();
  // The last heartbeat carries the final counts (a launcher reports them): it must arrive
  // before the participant is deleted, which discards what is unacknowledged.
  PublishNow();
  writer_->WaitForAcknowledgments(std::chrono::milliseconds(500));
}

void HeartbeatPublisher::PublishNow() {
  std::lock_guard<std::mutex> lock(mutex_);
  transport::HeartbeatMsg m;
  m.service = service_;
  m.host = host_;
  m.pid = static_cast<std::uint32_t>(getpid());
  m.seq = ++seq_;
  m.t_ns = rt::MonotonicNs();
  m.state = counters_.state.load();
  {
    std::lock_guard<std::mutex> d(counters_.detail_mutex);
    m.detail = counters_.detail;
  }
  m.k = counters_.k.load(std::memory_order_relaxed);
  m.samples_in = counters_.samples_in.load(std::memory_order_relaxed);
  m.samples_out = counters_.samples_out.load(std::memory_order_relaxed);
  m.rejected = counters_.rejected.load(std::memory_order_relaxed);
  m.late = counters_.late.load(std::memory_order_relaxed);
  m.lost = counters_.lost.load(std::memory_order_relaxed);
  m.deadline_missed = counters_.deadline_missed.load(std::memory_order_relaxed);
  m.loop_allocations = counters_.loop_allocations.load(std::memory_order_relaxed);
  m.overruns = counters_.overruns.load(std::memory_order_relaxed);
  m.latency_p50_us = counters_.latency_p50_us.load(std::memory_order_relaxed);
  m.latency_p99_us = counters_.latency_p99_us.load(std::memory_order_relaxed);
  m.latency_max_us = counters_.latency_max_us.load(std::memory_order_relaxed);
  m.top_accel_mps2 = counters_.top_accel_mps2.load(std::memory_order_relaxed);
  m.force_n = counters_.force_n.load(std::memory_order_relaxed);
  m.mode = counters_.mode.load(std::memory_order_relaxed);
  m.latched = counters_.latched.load(std::memory_order_relaxed);
  writer_->Write(m);
}

void HeartbeatPublisher::Run() {
  rt::UseNormalScheduling();  // heartbeats must never preempt the loop
  auto next = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    PublishNow();
    if (systemd_.active()) {
      const transport::ServiceState state = counters_.state.load();
      std::string status = transport::ServiceStateName(state);
      {
        std::lock_guard<std::mutex> d(counters_.detail_mutex);
        if (!counters_.detail.empty()) status += ": " + counters_.detail;
      }
      const bool ready = state == transport::ServiceState::kReady ||
                         state == transport::ServiceState::kRunning ||
                         state == transport::ServiceState::kFinished;
      systemd_.Tick(rt::MonotonicNs(), ready, counters_.alive_ns.load(std::memory_order_relaxed),
                    status);
    }
    next += period_;
    while (!stop_.load() && std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

EventPublisher::EventPublisher(transport::Participant& p, std::string source, double dt_s,
                               std::int64_t repeat_ns)
    : writer_(p.MakeWriter<transport::EventMsg>(transport::kEventTopic,
                                                transport::profile::kEventWriter)),
      source_(std::move(source)),
      dt_s_(dt_s),
      repeat_ns_(repeat_ns),
      slots_(kSlots) {
  last_sent_ns_.fill(std::numeric_limits<std::int64_t>::min());
  thread_ = std::thread([this] { Run(); });
}

EventPublisher::~EventPublisher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

bool EventPublisher::Claim(safety::Alarm code) {
  const auto i = static_cast<std::size_t>(code);
  if (i >= last_sent_ns_.size()) return false;
  const std::int64_t now = rt::MonotonicNs();
  std::lock_guard<std::mutex> lock(mutex_);
  if (last_sent_ns_[i] != std::numeric_limits<std::int64_t>::min() &&
      now - last_sent_ns_[i] < repeat_ns_) {
    return false;
  }
  last_sent_ns_[i] = now;
  return true;
}

void EventPublisher::Enqueue(transport::EventKind kind, std::uint64_t k, double t_s,
                             std::string_view code, std::uint8_t from, std::uint8_t to,
                             double value, std::string_view detail) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == slots_.size()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    Slot& s = slots_[(head_ + count_) % slots_.size()];
    s.kind = kind;
    s.k = k;
    s.t_s = t_s >= 0 ? t_s : static_cast<double>(k) * dt_s_;
    s.t_ns = rt::MonotonicNs();
    s.from = from;
    s.to = to;
    s.value = std::isfinite(value) ? value : 0.0;
    s.code.Set(code);
    s.detail.Set(detail);
    ++count_;
  }
  wake_.notify_one();
}

void EventPublisher::Run() {
  transport::EventMsg e;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || count_ > 0; });
    if (count_ == 0 && stop_) return;
    const Slot& s = slots_[head_];
    e.source = source_;
    e.seq = ++seq_;
    e.t_ns = s.t_ns;
    e.k = s.k;
    e.t_s = s.t_s;
    e.kind = s.kind;
    e.code.assign(s.code.view());
    e.from_mode = s.from;
    e.to_mode = s.to;
    e.value = s.value;
    e.detail.assign(s.detail.view());
    head_ = (head_ + 1) % slots_.size();
    --count_;
    lock.unlock();
    writer_->Write(e);
    lock.lock();
  }
}

bool EventPublisher::Alarm(std::uint64_t k, safety::Alarm code, double value,
                           std::string_view detail, double t_s) {
  if (!Claim(code)) return false;
  Enqueue(transport::EventKind::kAlarm, k, t_s, safety::AlarmName(code), 0, 0, value, detail);
  return true;
}

void EventPublisher::Transition(std::uint64_t k, double t_s, std::uint8_t from, std::uint8_t to,
                                std::string_view code, std::string_view detail) {
  Enqueue(transport::EventKind::kTransition, k, t_s, code, from, to, 0.0, detail);
}

void EventPublisher::Info(std::uint64_t k, double t_s, std::string_view code,
                          std::string_view detail, double value, std::uint8_t mode) {
  Enqueue(transport::EventKind::kInfo, k, t_s, code, 0, mode, value, detail);
}

std::uint64_t DeadlineCounter::Missed(std::int64_t gap_ns, std::int64_t period_ns) {
  const double periods = static_cast<double>(gap_ns) / static_cast<double>(period_ns);
  const double missed = std::round(periods) - 1.0;
  return missed > 0 ? static_cast<std::uint64_t>(missed) : 0;
}

void DeadlineCounter::OnSample(std::int64_t t_ns) {
  if (last_ns_ >= 0) {
    const std::uint64_t missed = Missed(t_ns - last_ns_, period_ns_);
    missed_ += missed;
    worst_ = std::max(worst_, missed);
  }
  last_ns_ = t_ns;
}

std::uint64_t DeadlineCounter::Pending(std::int64_t now_ns) const {
  return last_ns_ >= 0 ? Missed(now_ns - last_ns_, period_ns_) : 0;
}

bool WaitForStart(transport::Reader<transport::DirectiveMsg>& directives, const std::string& name,
                  Counters& counters, const std::function<std::string()>& unmatched) {
  bool started = false;
  while (!StopRequested()) {
    counters.Alive(rt::MonotonicNs());
    std::string missing = unmatched();
    while (missing.size() >= 2 && missing.compare(missing.size() - 2, 2, "; ") == 0) {
      missing.resize(missing.size() - 2);
    }
    counters.SetDetail(missing.empty() ? "" : "waiting for " + missing);
    if (missing.empty() && counters.state.load() == transport::ServiceState::kStarting) {
      counters.state.store(transport::ServiceState::kReady);
    }
    transport::DirectiveMsg d;
    while (directives.Take(d)) {
      if (d.target != "*" && d.target != name) continue;
      if (d.kind == transport::DirectiveKind::kStart) started = true;
      if (d.kind == transport::DirectiveKind::kStop) RequestStop();
    }
    if (started && missing.empty()) return true;
    directives.Wait(std::chrono::milliseconds(20));
  }
  return false;
}

bool StopDirected(transport::Reader<transport::DirectiveMsg>& directives, const std::string& name) {
  // Reused, with room for the usual target and reason: a loop that polls for STOP does not
  // allocate for every directive meant for another service.
  thread_local transport::DirectiveMsg d = [] {
    transport::DirectiveMsg m;
    m.target.reserve(64);
    m.reason.reserve(512);
    return m;
  }();
  bool stop = false;
  while (directives.Take(d)) {
    if ((d.target == "*" || d.target == name) && d.kind == transport::DirectiveKind::kStop) {
      stop = true;
    }
  }
  return stop;
}

int RunService(const ServiceOptions& o, const std::function<int()>& body) {
  auto logger = spdlog::stderr_color_mt(o.name);
  logger->set_pattern("[%H:%M:%S.%e] [" + o.name + "] [%^%l%$] %v");
  spdlog::set_default_logger(logger);
  InstallStopHandlers();
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "amdtdc-%s: error: %s\n", o.name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amdtdc-%s: failed: %s\n", o.name.c_str(), e.what());
    return 1;
  }
}

}  // namespace amdtdc::service
