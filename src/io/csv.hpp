// Time series as CSV: one header line of column names, then one line of numbers per sample.
// Plots, spreadsheets and pandas read it as it is.
#pragma once

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace wheatdem::io {

// Writes `file` as the run goes on. Unlike the frame and summary writers it writes the file
// in place (not to a .tmp renamed at the end): a time series grows for the whole run, and its
// rows so far should be on disk for a live plot, or after a crash, rather than lost with the
// .tmp. Rows are buffered and reach the file on flush() and on destruction, not every row.
class CsvWriter {
 public:
  // Creates (truncates) `file` and writes the header. Column names that hold a comma, quote
  // or line break are quoted (RFC 4180); put units in the names ("time_s", "force_N").
  // Throws std::runtime_error naming the path if the file cannot be created.
  CsvWriter(const std::filesystem::path& file, std::vector<std::string> columns);
  ~CsvWriter();  // flushes and closes; errors there are lost (a destructor cannot throw)

  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // One row, one value per column, printed %.10g (NaN and infinities as nan, inf, -inf).
  // Throws std::invalid_argument if the count does not match the columns.
  void row(std::span<const double> values);

  // Pushes buffered rows to the operating system (fflush). Throws std::runtime_error on a
  // write error (a full disk).
  void flush();

  const std::vector<std::string>& columns() const { return columns_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_buffer();
  void close() noexcept;

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::string buffer_;  // rows not yet handed to file_
};

}  // namespace wheatdem::io
