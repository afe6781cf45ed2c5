#include "amdtdc/record/record_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace amdtdc::record {
namespace {

constexpr std::size_t kMaxHeaderLine = 512;
constexpr std::size_t kReadBufferBytes = 1u << 20;

std::string OsError() { return std::strerror(errno); }

std::string HeaderLine(const TopicInfo& topic) {
  return std::string("topic=") + topic.topic + " type=" + topic.type +
         " version=" + std::to_string(kVersion) + "\n";
}

std::uint32_t LoadU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

std::int64_t LoadI64(const std::uint8_t* p) {
  std::uint64_t u = 0;
  for (int i = 0; i < 8; ++i) u |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<std::int64_t>(u);
}

}  // namespace

std::filesystem::path RecordPath(const std::filesystem::path& dir, const TopicInfo& topic) {
  return dir / (std::string(topic.name) + ".amdrec");
}

// ---------------------------------------------------------------------------------------------

RecordWriter::RecordWriter(const std::filesystem::path& path, const TopicInfo& topic,
                           std::size_t buffer_bytes)
    : path_(path), buffer_bytes_(buffer_bytes) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RecordError(path_.string() + ": cannot create: " + OsError());
  buffer_.reserve(buffer_bytes_ + 4096);
  buffer_.insert(buffer_.end(), kMagic.begin(), kMagic.end());
  const std::string line = HeaderLine(topic);
  buffer_.insert(buffer_.end(), line.begin(), line.end());
  Flush();  // an unwritable file shows at once, not after the first megabyte
}

RecordWriter::~RecordWriter() {
  if (fd_ < 0) return;
  try {
    Flush();
  } catch (const RecordError&) {
    // The caller did not Close(): it has chosen not to hear about errors.
  }
  ::close(fd_);
}

std::size_t RecordWriter::BeginRecord(std::int64_t t_recv_ns) {
  const std::size_t start = buffer_.size();
  buffer_.resize(start + 12);
  const auto t = static_cast<std::uint64_t>(t_recv_ns);
  for (int i = 0; i < 8; ++i) buffer_[start + 4 + i] = static_cast<std::uint8_t>(t >> (8 * i));
  return start;
}

void RecordWriter::EndRecord(std::size_t start) {
  const std::size_t length = buffer_.size() - start - 4;
  if (length > kMaxRecordBytes) {
    buffer_.resize(start);
    throw RecordError(path_.string() + ": a record of " + std::to_string(length) +
                      " bytes exceeds the format's limit of " + std::to_string(kMaxRecordBytes));
  }
  for (int i = 0; i < 4; ++i) buffer_[start + i] = static_cast<std::uint8_t>(length >> (8 * i));
  ++records_;
  if (buffer_.size() >= buffer_bytes_) Flush();
}

void RecordWriter::Flush() {
  if (fd_ < 0) throw RecordError(path_.string() + ": written after Close()");
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = OsError();
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(done));
      throw RecordError(path_.string() + ": write failed at byte " +
                        std::to_string(written_ + done) + ": " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  written_ += done;
  buffer_.clear();
}

void RecordWriter::Close() {
  if (fd_ < 0) return;
  Flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw RecordError(path_.string() + ": close failed: " + OsError());
}

// ---------------------------------------------------------------------------------------------

RecordReader::RecordReader(const std::filesystem::path& path, std::string_view expected_type)
    : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw RecordError(path_.string() + ": cannot open: " + OsError());
  std::setvbuf(file_, nullptr, _IOFBF, kReadBufferBytes);
  char magic[8];
  if (Read(magic, sizeof magic) != sizeof magic || std::string_view(magic, 8) != kMagic) {
    Corrupt(0, "not an amdtdc recording (no AMDREC1 magic)");
  }
  std::string line;
  for (char c = 0; line.size() < kMaxHeaderLine;) {
    if (Read(&c, 1) != 1) Corrupt(offset_, "the header line ends without a newline");
    if (c == '\n') break;
    line += c;
  }
  if (line.size() >= kMaxHeaderLine) Corrupt(8, "the header line is longer than 512 bytes");
  std::istringstream words(line);
  std::string word;
  std::string version;
  while (words >> word) {
    const auto eq = word.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    if (key == "topic") topic_ = value;
    if (key == "type") type_ = value;
    if (key == "version") version = value;
  }
  if (topic_.empty() || type_.empty() || version.empty()) {
    Corrupt(8, "header line '" + line + "' lacks topic=, type= or version=");
  }
  if (version != std::to_string(kVersion)) {
    Corrupt(8, "version=" + version + ": this build reads version " + std::to_string(kVersion));
  }
  if (!expected_type.empty() && type_ != expected_type) WrongType(expected_type);
}

RecordReader::~RecordReader() {
  if (file_) std::fclose(file_);
}

std::size_t RecordReader::Read(void* dst, std::size_t n) {
  const std::size_t got = std::fread(dst, 1, n, file_);
  if (got < n && std::ferror(file_)) {
    throw RecordError(path_.string() + ": read failed at byte " + std::to_string(offset_ + got) +
                      ": " + OsError());
  }
  offset_ += got;
  return got;
}

bool RecordReader::Next(std::int64_t& t_recv_ns, std::span<const std::uint8_t>& payload) {
  if (truncated_at_) return false;
  const std::uint64_t start = offset_;
  std::uint8_t head[4];
  const std::size_t got = Read(head, sizeof head);
  if (got == 0) return false;
  if (got < sizeof head) {
    truncated_at_ = start;
    return false;
  }
  const std::uint32_t length = LoadU32(head);
  if (length < 8 || length > kMaxRecordBytes) {
    Corrupt(start, "record length " + std::to_string(length) + " is outside [8, " +
                       std::to_string(kMaxRecordBytes) + "]");
  }
  record_.resize(length);
  if (Read(record_.data(), length) < length) {
    truncated_at_ = start;
    return false;
  }
  record_offset_ = start;
  t_recv_ns = LoadI64(record_.data());
  payload = std::span<const std::uint8_t>(record_.data() + 8, length - 8);
  return true;
}

std::string RecordReader::TruncationMessage() const {
  if (!truncated_at_) return {};
  return path_.string() + ": the last record (byte " + std::to_string(*truncated_at_) +
         ") is cut short, probably because the recorder was killed; the records before it are "
         "intact";
}

void RecordReader::Corrupt(std::uint64_t offset, const std::string& what) const {
  throw RecordError(path_.string() + ": byte " + std::to_string(offset) + ": " + what);
}

void RecordReader::WrongType(std::string_view expected) const {
  throw RecordError(path_.string() + ": holds " + type_ + " (topic " + topic_ + "), expected " +
                    std::string(expected));
}

}  // namespace amdtdc::record
