#include "amdtdc/record/csv_export.hpp"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <optional>
#include <type_traits>

#include "amdtdc/record/record_file.hpp"
#include "internal/fields.hpp"

namespace amdtdc::record {
namespace {

namespace fs = std::filesystem;

/// A CSV file being written: text lines into a buffer, to `path.tmp`, renamed on Close().
class TextFile {
 public:
  explicit TextFile(fs::path path) : path_(std::move(path)), tmp_(path_.string() + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (!file_) throw RecordError(path_.string() + ": cannot create: " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1u << 20);
  }
  ~TextFile() {
    if (!file_) return;
    std::fclose(file_);
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;

  void Line(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() ||
        std::fputc('\n', file_) == EOF) {
      Fail("write failed");
    }
    ++lines_;
  }
  void Close() {
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fclose(f) != 0) Fail("write failed");
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) throw RecordError(path_.string() + ": cannot rename from .tmp: " + ec.message());
  }
  CsvFile Result() const { return {path_, lines_ > 0 ? lines_ - 1 : 0}; }

 private:
  [[noreturn]] void Fail(const char* what) {
    throw RecordError(path_.string() + ": " + what + ": " + std::strerror(errno));
  }
  fs::path path_;
  fs::path tmp_;
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
};

void AppendQuoted(std::string& out, const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

/// Column names: one per field.
struct HeaderRow {
  std::string& out;
  template <typename T>
  void operator()(const char* name, const T&) {
    out += ',';
    out += name;
  }
};

/// One row's values, in the order of HeaderRow.
struct ValueRow {
  std::string& out;

  template <typename T>
  void operator()(const char*, const T& x) {
    out += ',';
    Put(x);
  }
  void Put(double d) {
    char buf[32];
    out.append(buf, std::to_chars(buf, buf + sizeof buf, d).ptr);
  }
  void Put(bool b) { out += b ? '1' : '0'; }
  template <typename T>
  requires std::is_integral_v<T>
  void Put(T i) {
    char buf[24];
    // uint8 fields are numbers (modes, flags), not characters.
    if constexpr (sizeof(T) == 1) {
      out.append(buf, std::to_chars(buf, buf + sizeof buf, static_cast<int>(i)).ptr);
    } else {
      out.append(buf, std::to_chars(buf, buf + sizeof buf, i).ptr);
    }
  }
  template <typename E>
  requires std::is_enum_v<E>
  void Put(E e) { Put(static_cast<std::underlying_type_t<E>>(e)); }
  void Put(const std::string& s) { AppendQuoted(out, s); }
  void Put(const std::vector<std::string>& v) {
    std::string joined;
    for (const std::string& s : v) joined += (joined.empty() ? "" : ";") + s;
    AppendQuoted(out, joined);
  }
  void Put(const std::vector<transport::ServiceHealthMsg>& v) { Put(v.size()); }
};

void Int(std::string& out, std::int64_t t) {
  char buf[24];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, t).ptr);
}

template <typename Msg>
CsvExport Convert(RecordReader& reader, const fs::path& out_dir) {
  TextFile csv(out_dir / reader.path().stem().concat(".csv"));
  std::string line = "t_recv_ns";
  Msg m{};
  internal::Fields(m, HeaderRow{line});
  csv.Line(line);

  constexpr bool kStatus = std::is_same_v<Msg, transport::StatusMsg>;
  std::optional<TextFile> services;
  if constexpr (kStatus) {
    services.emplace(out_dir / "status_services.csv");
    line = "t_recv_ns,status_seq,index";
    transport::ServiceHealthMsg h;
    internal::Fields(h, HeaderRow{line});
    services->Line(line);
  }
  std::int64_t t = 0;
  while (reader.Next(t, m)) {
    line.clear();
    Int(line, t);
    internal::Fields(m, ValueRow{line});
    csv.Line(line);
    if constexpr (kStatus) {
      for (std::size_t i = 0; i < m.services.size(); ++i) {
        line.clear();
        Int(line, t);
        line += ',';
        Int(line, static_cast<std::int64_t>(m.seq));
        line += ',';
        Int(line, static_cast<std::int64_t>(i));
        internal::Fields(m.services[i], ValueRow{line});
        services->Line(line);
      }
    }
  }
  csv.Close();
  CsvExport result;
  result.files.push_back(csv.Result());
  if constexpr (kStatus) {
    services->Close();
    result.files.push_back(services->Result());
  }
  result.warning = reader.TruncationMessage();
  return result;
}

}  // namespace

CsvExport ExportCsv(const fs::path& record_file, const fs::path& out_dir) {
  RecordReader reader(record_file);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw RecordError(out_dir.string() + ": cannot create the folder: " + ec.message());
  CsvExport result;
  const bool known = WithRecordedType(reader.type(), [&](auto id) {
    result = Convert<typename decltype(id)::type>(reader, out_dir);
  });
  if (known) return result;
  throw RecordError(record_file.string() + ": type=" + reader.type() +
                    " is not a recorded message type");
}

}  // namespace amdtdc::record
