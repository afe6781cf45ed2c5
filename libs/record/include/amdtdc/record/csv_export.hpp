#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace amdtdc::record {

/// One CSV file written by ExportCsv.
struct CsvFile {
  std::filesystem::path path;
  std::uint64_t rows = 0;  ///< data rows (without the header)
};

struct CsvExport {
  std::vector<CsvFile> files;
  std::string warning;  ///< RecordReader::TruncationMessage() of the source, or empty
};

/// Converts one record file (any recorded type, from its header) into `out_dir/<stem>.csv`:
/// a header row `t_recv_ns,<fields in declaration order>`, one row per record. Numbers as
/// they read back exactly (`nan`, `inf` included), enums and bools as integers, strings
/// CSV-quoted when needed. A status record's `services` column holds the number of services;
/// the services themselves go to `out_dir/status_services.csv`, one row per service per status
/// (t_recv_ns, status_seq, index, then the ServiceHealthMsg fields). `alarms` is one column,
/// the codes joined by ';'. Each CSV is written to a temporary file and renamed when complete.
/// Creates out_dir if needed. Throws RecordError naming the file (source or output).
CsvExport ExportCsv(const std::filesystem::path& record_file, const std::filesystem::path& out_dir);

}  // namespace amdtdc::record
