// A small JSON tree builder for run summaries and metadata, plus the atomic text-file write
// every results file goes through. Output only: wheatdem reads its inputs as TOML, so there
// is no parser here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace wheatdem::io {

// One JSON value. Objects keep their keys in insertion order, so that a summary reads in the
// order the code wrote it and two runs' summaries diff line by line.
//
//   Json j;                       // null
//   j["spheres"] = 80000;         // a null becomes an object on first operator[]
//   j["speed_rpm"] = 900.0;
//   j["boxes"].push_back(0.12);   // a null becomes an array on first push_back
//   std::string text = j.dump(2);
class Json {
 public:
  enum class Kind : std::uint8_t { kNull, kBool, kInteger, kNumber, kString, kArray, kObject };

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool b) : kind_(Kind::kBool), bool_(b) {}
  Json(double x) : kind_(Kind::kNumber), number_(x) {}
  Json(float x) : Json(static_cast<double>(x)) {}
  // Integers are kept exact (ids and step counts can exceed 2^53, where a double rounds).
  template <class T>
    requires(std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, char>)
  Json(T i) : kind_(Kind::kInteger), integer_(static_cast<std::int64_t>(i)) {}
  Json(std::string s) : kind_(Kind::kString), string_(std::move(s)) {}
  Json(std::string_view s) : kind_(Kind::kString), string_(s) {}
  // Without this overload a string literal would convert to bool.
  Json(const char* s) : kind_(Kind::kString), string_(s) {}

  static Json object();
  static Json array();

  Kind kind() const { return kind_; }
  // Members of an object or elements of an array; 0 for scalars.
  std::size_t size() const;

  // Member `key`, inserted as null if absent. A null value turns into an empty object first;
  // any other non-object throws std::logic_error.
  Json& operator[](std::string_view key);
  // Appends to an array (a null turns into an empty array first; other kinds throw).
  Json& push_back(Json value);

  // indent > 0: one member or element per line, nested by `indent` spaces; indent <= 0: all
  // on one line with no spaces. Finite doubles print as %.17g (round-trips exactly), NaN and
  // infinities as null (JSON has no spelling for them).
  std::string dump(int indent = 2) const;

 private:
  void dump_to(std::string& out, int indent, int depth) const;

  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  std::int64_t integer_ = 0;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> elements_;                         // kArray
  std::vector<std::pair<std::string, Json>> members_;  // kObject, in insertion order
};

// Appends `s` to `out` as a quoted JSON string: quote, backslash and control characters
// escaped; other bytes (UTF-8) pass through.
void append_json_string(std::string& out, std::string_view s);

// Appends a JSON number: %.17g for finite values, `null` otherwise.
void append_json_number(std::string& out, double x);

// Writes `text` to `file.tmp` and renames it onto `file`, so that a reader (ParaView, a plot
// script, a resumed run) sees the old file or the new one, never a half-written one, and a
// failed run leaves earlier results intact. Throws std::runtime_error naming the path.
void write_text_file_atomic(const std::filesystem::path& file, std::string_view text);

}  // namespace wheatdem::io
