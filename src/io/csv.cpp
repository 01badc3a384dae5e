#include "io/csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace wheatdem::io {

namespace {

// Buffered rows are handed to stdio in chunks of about this size: one fwrite per chunk
// instead of per number, without holding a long run's series in memory.
constexpr std::size_t kChunkBytes = 1 << 16;

void append_csv_field(std::string& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out += s;
    return;
  }
  out.push_back('"');
  for (const char c : s) {
    if (c == '"') out.push_back('"');  // a quote inside a quoted field is doubled
    out.push_back(c);
  }
  out.push_back('"');
}

void append_csv_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  // to_chars: %.10g without printf's locale dependence (a decimal comma would split fields).
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 10);
  out.append(buf, r.ptr);
}

}  // namespace

CsvWriter::CsvWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : path_(file), columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvWriter " + path_.string() + ": no columns");
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
  }
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c > 0) buffer_.push_back(',');
    append_csv_field(buffer_, columns_[c]);
  }
  buffer_.push_back('\n');
}

CsvWriter::~CsvWriter() { close(); }

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : path_(std::move(other.path_)),
      columns_(std::move(other.columns_)),
      file_(std::exchange(other.file_, nullptr)),
      buffer_(std::move(other.buffer_)) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    columns_ = std::move(other.columns_);
    file_ = std::exchange(other.file_, nullptr);
    buffer_ = std::move(other.buffer_);
  }
  return *this;
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != columns_.size()) {
    throw std::invalid_argument("CsvWriter " + path_.string() + ": row of " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  }
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (c > 0) buffer_.push_back(',');
    append_csv_number(buffer_, values[c]);
  }
  buffer_.push_back('\n');
  if (buffer_.size() >= kChunkBytes) write_buffer();
}

void CsvWriter::write_buffer() {
  if (file_ == nullptr || buffer_.empty()) return;
  const std::size_t want = buffer_.size();
  const std::size_t written = std::fwrite(buffer_.data(), 1, want, file_);
  const int err = errno;
  buffer_.clear();
  if (written != want) {
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(err));
  }
}

void CsvWriter::flush() {
  if (file_ == nullptr) return;
  write_buffer();
  if (std::fflush(file_) != 0 || std::ferror(file_)) {
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
  }
}

void CsvWriter::close() noexcept {
  if (file_ == nullptr) return;
  if (!buffer_.empty()) std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  buffer_.clear();
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace wheatdem::io
