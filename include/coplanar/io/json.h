#pragma once
// A tiny JSON value and writer for summary.json and `coplanar eval --json`
// (no third-party dependency). Objects keep their keys in insertion order
// so files read top to bottom the way they were written.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace coplanar {

class Json {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Json() = default;  // null
  Json(std::nullptr_t) {}
  Json(bool value) : type_(Type::kBool), bool_(value) {}
  Json(int value) : type_(Type::kNumber), number_(value) {}
  Json(long value)
      : type_(Type::kNumber), number_(static_cast<double>(value)) {}
  Json(long long value)
      : type_(Type::kNumber), number_(static_cast<double>(value)) {}
  Json(unsigned long value)
      : type_(Type::kNumber), number_(static_cast<double>(value)) {}
  Json(unsigned long long value)
      : type_(Type::kNumber), number_(static_cast<double>(value)) {}
  // Non-finite numbers are written as null (JSON has no NaN).
  Json(double value) : type_(Type::kNumber), number_(value) {}
  Json(const char* value) : type_(Type::kString), string_(value) {}
  Json(std::string value) : type_(Type::kString), string_(std::move(value)) {}

  static Json Array();
  static Json Object();
  // An array of numbers.
  static Json Numbers(const std::vector<double>& values);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool is_object() const { return type_ == Type::kObject; }
  bool is_array() const { return type_ == Type::kArray; }

  // Object access: inserts a null member when absent (turns a null into an
  // object). Throws std::logic_error on a non-object.
  Json& operator[](const std::string& key);
  // nullptr when absent or not an object.
  const Json* Get(const std::string& key) const;
  // Appends to an array (turns a null into an array).
  Json& Push(Json value);

  size_t size() const;
  const Json& at(size_t i) const { return items_.at(i); }
  const std::vector<std::pair<std::string, Json>>& members() const {
    return members_;
  }
  double number() const { return number_; }
  bool boolean() const { return bool_; }
  const std::string& string() const { return string_; }

  // indent < 0: one line; otherwise pretty with `indent` spaces per level.
  std::string Dump(int indent = 2) const;

  // Parses a JSON text (for tests and for reading summary.json back).
  // Throws std::runtime_error with the offset of the problem.
  static Json Parse(const std::string& text);

 private:
  void DumpTo(std::string* out, int indent, int depth) const;
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> items_;
  std::vector<std::pair<std::string, Json>> members_;
};

// Escapes a string for JSON (quotes included).
std::string JsonQuote(const std::string& text);

// Writes `value` (pretty, trailing newline) to `path`; throws InputError
// naming the file when it cannot be written.
void WriteJsonFile(const std::string& path, const Json& value);

}  // namespace coplanar
