#include "io/json.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace wheatdem::io {

Json Json::object() {
  Json j;
  j.kind_ = Kind::kObject;
  return j;
}

Json Json::array() {
  Json j;
  j.kind_ = Kind::kArray;
  return j;
}

std::size_t Json::size() const {
  if (kind_ == Kind::kArray) return elements_.size();
  if (kind_ == Kind::kObject) return members_.size();
  return 0;
}

Json& Json::operator[](std::string_view key) {
  if (kind_ == Kind::kNull) kind_ = Kind::kObject;
  if (kind_ != Kind::kObject) throw std::logic_error("Json: operator[] on a value that is not an object");
  // Linear search: summaries have tens of keys, and insertion order matters more than lookup.
  for (auto& [name, value] : members_) {
    if (name == key) return value;
  }
  members_.emplace_back(std::string(key), Json{});
  return members_.back().second;
}

Json& Json::push_back(Json value) {
  if (kind_ == Kind::kNull) kind_ = Kind::kArray;
  if (kind_ != Kind::kArray) throw std::logic_error("Json: push_back on a value that is not an array");
  elements_.push_back(std::move(value));
  return elements_.back();
}

void append_json_string(std::string& out, std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  out.push_back('"');
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (u < 0x20) {  // the other control characters have no short escape
          out += "\\u00";
          out.push_back(kHex[u >> 4]);
          out.push_back(kHex[u & 0xF]);
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
}

void append_json_number(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  // to_chars with precision 17 is %.17g without the locale dependence of printf (a German
  // locale would write a decimal comma and break the JSON).
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

namespace {

void newline_indent(std::string& out, int indent, int depth) {
  if (indent <= 0) return;
  out.push_back('\n');
  out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(depth), ' ');
}

[[noreturn]] void throw_write_error(const std::filesystem::path& file, const std::filesystem::path& tmp,
                                   const char* what, int err) {
  std::remove(tmp.c_str());
  throw std::runtime_error("cannot write " + file.string() + ": " + what + " " + tmp.string() + ": " +
                           std::strerror(err));
}

}  // namespace

void Json::dump_to(std::string& out, int indent, int depth) const {
  switch (kind_) {
    case Kind::kNull: out += "null"; return;
    case Kind::kBool: out += bool_ ? "true" : "false"; return;
    case Kind::kInteger: {
      char buf[24];
      const auto r = std::to_chars(buf, buf + sizeof buf, integer_);
      out.append(buf, r.ptr);
      return;
    }
    case Kind::kNumber: append_json_number(out, number_); return;
    case Kind::kString: append_json_string(out, string_); return;
    case Kind::kArray: {
      out.push_back('[');
      for (std::size_t k = 0; k < elements_.size(); ++k) {
        if (k > 0) out.push_back(',');
        newline_indent(out, indent, depth + 1);
        elements_[k].dump_to(out, indent, depth + 1);
      }
      if (!elements_.empty()) newline_indent(out, indent, depth);
      out.push_back(']');
      return;
    }
    case Kind::kObject: {
      out.push_back('{');
      for (std::size_t k = 0; k < members_.size(); ++k) {
        if (k > 0) out.push_back(',');
        newline_indent(out, indent, depth + 1);
        append_json_string(out, members_[k].first);
        out += indent > 0 ? ": " : ":";
        members_[k].second.dump_to(out, indent, depth + 1);
      }
      if (!members_.empty()) newline_indent(out, indent, depth);
      out.push_back('}');
      return;
    }
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  if (indent > 0) out.push_back('\n');  // text files end with a newline
  return out;
}

void write_text_file_atomic(const std::filesystem::path& file, std::string_view text) {
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw_write_error(file, tmp, "cannot create", errno);
  // One fwrite of the whole buffer: the callers build complete files in memory.
  const std::size_t written = text.empty() ? 0 : std::fwrite(text.data(), 1, text.size(), f);
  const int write_errno = errno;
  if (written != text.size()) {
    std::fclose(f);
    throw_write_error(file, tmp, "short write to", write_errno);
  }
  // fclose flushes; a full disk often shows up only here.
  if (std::fclose(f) != 0) throw_write_error(file, tmp, "cannot finish", errno);
  // No fsync: the rename protects against our own crashes and kills, which is what matters
  // for results; surviving a power cut is not worth a disk flush per frame.
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + file.string() + ": cannot rename " + tmp.string() + ": " +
                             ec.message());
  }
}

}  // namespace wheatdem::io
