// `amdtdc recording-csv` and `amdtdc replay`: what to do with a folder written by
// amdtdc-recorder (docs/recording.md).
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <queue>
#include <thread>
#include <type_traits>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/record/csv_export.hpp"
#include "amdtdc/record/record_file.hpp"
#include "amdtdc/transport/participant.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;

/// The record files of a recording folder, sorted by name. Throws InputError if there are none.
std::vector<fs::path> RecordFiles(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": not a folder (give the folder amdtdc-recorder wrote)");
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".amdrec") files.push_back(e.path());
  }
  if (files.empty()) {
    throw InputError(dir.string() + ": no .amdrec files (is it a folder amdtdc-recorder wrote?)");
  }
  std::sort(files.begin(), files.end());
  return files;
}

// --- replay ----------------------------------------------------------------------------------

std::atomic<int> g_signal{0};
void OnSignal(int s) { g_signal.store(s); }

constexpr double kWaitForReadersS = 5.0;
/// After the first match: the other end matches a moment later, and a best-effort reader drops
/// samples from a writer it has not matched yet.
constexpr auto kSettle = std::chrono::milliseconds(250);
/// Before deleting the writers: time for the reliable ones to repair their last samples.
constexpr auto kLinger = std::chrono::milliseconds(500);

/// One record file being replayed: its reader, the next record, the writer it goes to.
class Source {
 public:
  virtual ~Source() = default;
  /// Reads the next record; false at the end of the file (or a truncated last record).
  virtual bool Advance() = 0;
  virtual void Publish() = 0;
  virtual int MatchedReaders() const = 0;
  std::int64_t t() const { return t_; }
  const std::string& name() const { return name_; }
  std::uint64_t sent = 0;
  std::uint64_t refused = 0;  ///< Writer::Write returned false (malformed, or refused)

 protected:
  std::string name_;
  std::int64_t t_ = 0;
};

template <typename Msg>
class TypedSource final : public Source {
 public:
  TypedSource(const fs::path& file, transport::Participant& p, const char* profile)
      : reader_(file, record::TopicOf<Msg>::kInfo.type),
        writer_(p.MakeWriter<Msg>(reader_.topic(), profile)) {
    name_ = file.stem().string();
  }
  bool Advance() override { return reader_.Next(t_, msg_); }
  void Publish() override {
    if (writer_->Write(msg_)) {
      ++sent;
    } else {
      ++refused;
    }
  }
  int MatchedReaders() const override { return writer_->MatchedReaders(); }

 private:
  record::RecordReader reader_;
  std::unique_ptr<transport::Writer<Msg>> writer_;
  Msg msg_{};
};

struct FileSummary {
  std::string name;
  std::string type;
  std::uint64_t records = 0;
  std::int64_t first_t = 0, last_t = 0;
  std::string warning;
};

/// Reads a file through once: its record count and time span, and any corruption before
/// anything is published.
template <typename Msg>
FileSummary Scan(record::RecordReader& r, const fs::path& file) {
  FileSummary s;
  s.name = file.stem().string();
  s.type = r.type();
  std::int64_t t = 0;
  Msg m{};
  while (r.Next(t, m)) {
    if (s.records++ == 0) s.first_t = t;
    s.last_t = t;
  }
  s.warning = r.TruncationMessage();
  return s;
}

FileSummary ScanFile(const fs::path& file) {
  record::RecordReader r(file);
  FileSummary s;
  const bool known = record::WithRecordedType(
      r.type(), [&](auto id) { s = Scan<typename decltype(id)::type>(r, file); });
  if (!known) throw InputError(file.string() + ": type=" + r.type() + " is not a recorded type");
  return s;
}

/// The writer profile each recorded topic is replayed with.
template <typename Msg>
const char* ReplayProfile() {
  namespace qos = transport::profile;
  if constexpr (std::is_same_v<Msg, transport::StatusMsg> ||
                std::is_same_v<Msg, transport::HeartbeatMsg>) {
    return qos::kStatusWriter;
  } else if constexpr (std::is_same_v<Msg, transport::EventMsg>) {
    return qos::kEventWriter;
  } else if constexpr (std::is_same_v<Msg, transport::DirectiveMsg>) {
    return qos::kDirectiveWriter;
  } else {
    static_assert(record::TopicOf<Msg>::kInfo.loop);
    return qos::kLoopWriter;
  }
}

std::unique_ptr<Source> MakeSource(const fs::path& file, const std::string& type,
                                   transport::Participant& p) {
  std::unique_ptr<Source> source;
  record::WithRecordedType(type, [&](auto id) {
    using Msg = typename decltype(id)::type;
    source = std::make_unique<TypedSource<Msg>>(file, p, ReplayProfile<Msg>());
  });
  return source;
}

void WaitForReaders(const std::vector<std::unique_ptr<Source>>& sources, int domain) {
  auto matched = [&] {
    return std::any_of(sources.begin(), sources.end(),
                       [](const auto& s) { return s->MatchedReaders() > 0; });
  };
  if (!matched()) {
    std::fprintf(stderr, "replay: waiting up to %.0f s for a reader on domain %d ...\n",
                 kWaitForReadersS, domain);
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(kWaitForReadersS);
    while (!matched() && std::chrono::steady_clock::now() < give_up && g_signal.load() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!matched()) {
      std::fprintf(stderr, "replay: no reader after %.0f s; replaying anyway\n", kWaitForReadersS);
      return;
    }
  }
  std::this_thread::sleep_for(kSettle);
}

}  // namespace

int RecordingCsv(const RecordingCsvOptions& o) {
  const fs::path out = o.out.empty() ? fs::path(o.dir) : fs::path(o.out);
  const std::vector<fs::path> files = RecordFiles(o.dir);
  PrepareOutDir(out);
  for (const fs::path& f : files) {
    record::CsvExport e;
    try {
      e = record::ExportCsv(f, out);
    } catch (const record::RecordError& err) {
      throw InputError(err.what());
    }
    for (const record::CsvFile& c : e.files) {
      std::printf("wrote %s (%llu rows)\n", c.path.string().c_str(),
                  static_cast<unsigned long long>(c.rows));
    }
    if (!e.warning.empty()) std::fprintf(stderr, "amdtdc: warning: %s\n", e.warning.c_str());
  }
  return 0;
}

int Replay(const ReplayOptions& o) {
  if (!(o.speed > 0) || !std::isfinite(o.speed)) {
    throw InputError("--speed " + std::to_string(o.speed) + ": must be a number > 0");
  }
  // Every file is read through first: the totals for the progress line, and a corrupt file is
  // reported before anything is published.
  std::vector<FileSummary> files;
  std::vector<fs::path> paths;
  for (const fs::path& f : RecordFiles(o.dir)) {
    try {
      files.push_back(ScanFile(f));
    } catch (const record::RecordError& e) {
      throw InputError(e.what());
    }
    paths.push_back(f);
  }
  std::int64_t t_first = INT64_MAX, t_last = INT64_MIN;
  std::uint64_t total = 0;
  for (const FileSummary& s : files) {
    if (!s.warning.empty()) std::fprintf(stderr, "amdtdc: warning: %s\n", s.warning.c_str());
    if (s.type == "DirectiveMsg" && !o.with_directives) continue;
    total += s.records;
    if (s.records > 0) {
      t_first = std::min(t_first, s.first_t);
      t_last = std::max(t_last, s.last_t);
    }
  }
  const double span_s = total > 0 ? static_cast<double>(t_last - t_first) * 1e-9 : 0.0;

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  transport::Participant participant({o.domain, "amdtdc-replay", {}});
  std::vector<std::unique_ptr<Source>> sources;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (files[i].type == "DirectiveMsg" && !o.with_directives) continue;
    try {
      sources.push_back(MakeSource(paths[i], files[i].type, participant));
    } catch (const record::RecordError& e) {
      throw InputError(e.what());
    }
  }
  WaitForReaders(sources, o.domain);

  // Merge the files by receive time: the next record of each file in a min-heap.
  auto later = [&](std::size_t a, std::size_t b) {
    return sources[a]->t() != sources[b]->t() ? sources[a]->t() > sources[b]->t() : a > b;
  };
  std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> next(later);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i]->Advance()) next.push(i);
  }
  const bool tty = isatty(STDERR_FILENO) != 0;
  const std::int64_t wall0 = rt::MonotonicNs();
  std::int64_t next_progress = wall0 + 1'000'000'000;
  std::uint64_t done = 0;
  double at_s = 0.0;
  while (!next.empty() && g_signal.load() == 0) {
    const std::size_t i = next.top();
    next.pop();
    Source& s = *sources[i];
    at_s = static_cast<double>(s.t() - t_first) * 1e-9;
    if (!o.fast) rt::SleepUntilNs(wall0 + static_cast<std::int64_t>(at_s / o.speed * 1e9));
    s.Publish();
    ++done;
    if (s.Advance()) next.push(i);
    if (const std::int64_t now = rt::MonotonicNs(); now >= next_progress) {
      std::fprintf(stderr, "%sreplay: %7.2f / %.2f s recorded, %llu / %llu samples%s",
                   tty ? "\r" : "", at_s, span_s, static_cast<unsigned long long>(done),
                   static_cast<unsigned long long>(total), tty ? "   " : "\n");
      next_progress = now + 1'000'000'000;
    }
  }
  const double wall_s = static_cast<double>(rt::MonotonicNs() - wall0) * 1e-9;
  if (tty && wall_s >= 1.0) std::fprintf(stderr, "\n");
  std::this_thread::sleep_for(kLinger);

  char pace[32] = "fast";
  if (!o.fast) std::snprintf(pace, sizeof pace, "speed %g", o.speed);
  std::printf("replayed %llu of %llu samples (%.2f s recorded) in %.2f s on domain %d (%s)%s\n",
              static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), span_s,
              wall_s, o.domain, pace, g_signal.load() ? ", stopped by a signal" : "");
  for (const auto& s : sources) {
    std::printf("  %-14s %10llu sent", s->name().c_str(), static_cast<unsigned long long>(s->sent));
    if (s->refused > 0) {
      std::printf(", %llu refused by the writer", static_cast<unsigned long long>(s->refused));
    }
    std::printf("\n");
  }
  for (const FileSummary& f : files) {
    if (f.type == "DirectiveMsg" && !o.with_directives) {
      std::printf("  %-14s %10llu not replayed (--with-directives replays them)\n", f.name.c_str(),
                  static_cast<unsigned long long>(f.records));
    }
  }
  return g_signal.load() ? 128 + g_signal.load() : 0;
}

}  // namespace amdtdc::cli
