#pragma once

#include <string>
#include <string_view>

namespace amdtdc {

/// A small streaming JSON writer for summary files. Non-finite numbers are written as null so
/// that the output is always valid JSON (and a diverged run never writes NaN or Inf).
class JsonWriter {
 public:
  JsonWriter& BeginObject(std::string_view key = {});
  JsonWriter& EndObject();
  JsonWriter& BeginArray(std::string_view key = {});
  JsonWriter& EndArray();
  JsonWriter& Number(std::string_view key, double value);
  JsonWriter& Integer(std::string_view key, long long value);
  JsonWriter& Bool(std::string_view key, bool value);
  JsonWriter& String(std::string_view key, std::string_view value);
  const std::string& str() const { return out_; }

 private:
  void Key(std::string_view key);
  static void Escape(std::string& out, std::string_view s);
  std::string out_;
  int depth_ = 0;
  bool first_ = true;
};

}  // namespace amdtdc
