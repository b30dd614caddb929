// Minimal JSON line writer for the CLI's output contract: numbers with 17 significant digits,
// escaped strings, null for absent values. One object per line.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace beliefguard::cli {

/// Builds one JSON value in a string; keys and values are appended in call order.
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);
  JsonWriter& value(double v);  // %.17g; non-finite becomes null
  JsonWriter& value(std::optional<double> v);
  JsonWriter& value(std::size_t v);
  JsonWriter& value(std::optional<std::size_t> v);
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& null();
  JsonWriter& array(const Eigen::Ref<const Eigen::VectorXd>& v);

  const std::string& str() const { return out_; }

 private:
  void separate();
  std::string out_;
  bool need_comma_ = false;
};

std::string format_double(double v);  // %.17g
std::string json_escape(std::string_view s);

}  // namespace beliefguard::cli
