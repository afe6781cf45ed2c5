#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace amdtdc {

/// A numeric table read from a CSV file: a header row of column names, then rows of finite
/// numbers. Stored row-major: value(r, c) = values[r * columns.size() + c].
struct NumericTable {
  std::vector<std::string> columns;
  std::vector<double> values;
  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  double at(std::size_t r, std::size_t c) const { return values[r * columns.size() + c]; }
  /// Line number in the file of data row r (1-based, counting the header).
  std::vector<int> line_of_row;
};

/// Reads a CSV file with a header. Every data row must have as many fields as the header and
/// every field must be a finite number. Blank lines are skipped, `#` starts a comment line.
/// Throws InputError naming the file, the line, the column and the value.
NumericTable ReadNumericCsv(const std::filesystem::path& path);

/// Reads a CSV of numbers without a header (e.g. a mass matrix). Throws InputError as above.
std::vector<std::vector<double>> ReadNumericCsvNoHeader(const std::filesystem::path& path);

/// Writes numbers as CSV quickly (std::to_chars, 12 significant digits by default). Writes to
/// `path.tmp` and renames on Close() so that an interrupted run never leaves a file that looks
/// complete.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header,
            int significant_digits = 12);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Appends one row; values.size() must equal the header size.
  void Row(const double* values, std::size_t count);
  void Row(const std::vector<double>& values) { Row(values.data(), values.size()); }
  /// Flushes, checks for write errors and moves the file into place. Throws on failure.
  void Close();

 private:
  void Put(double v);
  std::filesystem::path path_;
  std::filesystem::path tmp_path_;
  std::FILE* file_ = nullptr;
  std::size_t columns_;
  int digits_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

/// One field of a text CSV row, as RFC 4180 has it: the text as is, unless it holds a comma,
/// a double quote, CR or LF; then in double quotes, each double quote doubled
/// (`say "hi"` → `"say ""hi"""`).
std::string CsvField(std::string_view text);

/// Writes text to path atomically (temp file + rename). Throws std::runtime_error on failure.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace amdtdc
