// Reads a JSON object field by field while tracking the JSON pointer of each value and the keys
// consumed, so that a misspelt or unknown key, a wrong type or a value out of range is reported
// with its location, the rule it breaks and the value (pbrt's ReportUnused, applied to JSON).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "pdsfem/status.h"

namespace pdsfem::io {

class JsonReader {
 public:
  // `doc` must outlive the reader. `pointer` is the JSON pointer of `doc` ("" for the root).
  JsonReader(const nlohmann::json& doc, std::string pointer);

  // Each reader leaves the target untouched when the key is absent (the default stays).
  void number(const char* key, double& out, double min, double max, bool min_open = false);
  void integer(const char* key, std::int64_t& out, std::int64_t min, std::int64_t max);
  void integer(const char* key, int& out, int min, int max);
  void boolean(const char* key, bool& out);
  void string(const char* key, std::string& out, std::size_t max_length);
  // A string from a fixed set; `choose` maps a name to the value, false when unknown.
  void choice(const char* key, const std::string& allowed, const std::function<bool(const std::string&)>& choose);
  // A nullable number: null clears `out`. The minimum is excluded unless min_open is false.
  void optional_number(const char* key, std::optional<double>& out, double min, double max, bool min_open = true);
  // A number in [min, max], or the string `word` (sets is_word and leaves `out`).
  void number_or_word(const char* key, double& out, double min, double max, const char* word, bool& is_word);
  // A nested object handled by `read`.
  void object(const char* key, const std::function<void(JsonReader&)>& read);
  // A fixed-length array of numbers.
  void number_array(const char* key, double* out, int length, double min, double max, bool min_open);

  // Call last: reports the first unknown key. Returns the first error seen, if any.
  Status finish();
  void fail(const std::string& key, const std::string& message);
  bool failed() const { return !status_.is_ok(); }
  std::string pointer_of(const std::string& key) const;

 private:
  const nlohmann::json* find(const char* key);
  const nlohmann::json& doc_;
  std::string pointer_;
  std::set<std::string> seen_;
  Status status_;
};

// A value rendered for an error message, cut to a readable length.
std::string describe_value(const nlohmann::json& value);

}  // namespace pdsfem::io
