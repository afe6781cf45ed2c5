#include "amdtdc/common/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "amdtdc/common/error.hpp"

namespace amdtdc {
namespace {

std::string Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    out.push_back(Trim(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool IsSkippable(const std::string& line) {
  std::string t = Trim(line);
  return t.empty() || t[0] == '#';
}

double ParseField(const std::string& field, const std::string& file, int line,
                  const std::string& column) {
  double v = 0.0;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (field.empty() || ec != std::errc() || ptr != last) {
    throw InputError(Where(file, line) + "column " + column + " = '" + field +
                     "': expected a number");
  }
  if (!std::isfinite(v)) {
    throw InputError(Where(file, line) + "column " + column + " = " + field +
                     ": expected a finite number");
  }
  return v;
}

std::ifstream Open(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open file for reading");
  return in;
}

}  // namespace

NumericTable ReadNumericCsv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in = Open(path);
  NumericTable table;
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (IsSkippable(line)) continue;
    std::vector<std::string> fields = SplitFields(line);
    if (!have_header) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        if (fields[c].empty()) {
          throw InputError(Where(file, line_no) + "header column " + std::to_string(c + 1) +
                           " is empty: expected a column name");
        }
      }
      table.columns = fields;
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw InputError(Where(file, line_no) + "row has " + std::to_string(fields.size()) +
                       " fields: expected " + std::to_string(table.columns.size()) +
                       " (one per header column)");
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      table.values.push_back(ParseField(fields[c], file, line_no, table.columns[c]));
    }
    table.line_of_row.push_back(line_no);
  }
  if (!have_header) throw InputError(file + ": file is empty: expected a header row");
  return table;
}

std::vector<std::vector<double>> ReadNumericCsvNoHeader(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in = Open(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (IsSkippable(line)) continue;
    std::vector<std::string> fields = SplitFields(line);
    std::vector<double> row;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      row.push_back(ParseField(fields[c], file, line_no, std::to_string(c + 1)));
    }
    if (!rows.empty() && row.size() != rows.front().size()) {
      throw InputError(Where(file, line_no) + "row has " + std::to_string(row.size()) +
                       " fields: expected " + std::to_string(rows.front().size()) +
                       " like the first row");
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(file + ": file has no numbers");
  return rows;
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header,
                     int significant_digits)
    : path_(path),
      tmp_path_(path.string() + ".tmp"),
      columns_(header.size()),
      digits_(significant_digits),
      buffer_(1 << 20) {
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (!file_) throw std::runtime_error(tmp_path_.string() + ": cannot open for writing");
  std::string h;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i) h += ',';
    h += header[i];
  }
  h += '\n';
  std::fwrite(h.data(), 1, h.size(), file_);
}

CsvWriter::~CsvWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
  }
}

void CsvWriter::Put(double v) {
  if (buffer_.size() - used_ < 64) {
    std::fwrite(buffer_.data(), 1, used_, file_);
    used_ = 0;
  }
  char* begin = buffer_.data() + used_;
  auto [ptr, ec] = std::to_chars(begin, begin + 48, v, std::chars_format::general, digits_);
  used_ += static_cast<std::size_t>(ptr - begin);
}

void CsvWriter::Row(const double* values, std::size_t count) {
  for (std::size_t i = 0; i < count && i < columns_; ++i) {
    if (i) buffer_[used_++] = ',';
    Put(values[i]);
  }
  buffer_[used_++] = '\n';
}

void CsvWriter::Close() {
  if (!file_) return;
  std::fwrite(buffer_.data(), 1, used_, file_);
  used_ = 0;
  bool failed = std::ferror(file_) != 0;
  failed |= std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed) throw std::runtime_error(tmp_path_.string() + ": write failed (disk full?)");
  std::filesystem::rename(tmp_path_, path_);
}

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

void WriteFileAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(tmp.string() + ": write failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace amdtdc
