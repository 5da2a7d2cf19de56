// See json_reader.h. The first error wins; later reads are skipped so one message names one field.
#include "io/json_reader.h"

#include <cmath>
#include <sstream>

#include "pdsfem/json_file.h"

namespace pdsfem::io {

namespace {
// Writes at most about `budget` characters of `value`, descending at most `depth` levels, so a
// 10 MB array costs nothing and 100000 nested arrays cannot overflow the stack (nlohmann's dump()
// recurses once per level and crashed `pdsfem validate` on deeply nested input).
void describe_into(const nlohmann::json& value, int depth, std::size_t budget, std::string& out) {
  if (out.size() > budget) return;
  if (!value.is_structured()) {
    out += value.dump();
    return;
  }
  bool is_object = value.is_object();
  out += is_object ? '{' : '[';
  if (depth <= 0) {
    if (!value.empty()) out += "...";
  } else {
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (out.size() > budget) {
        out += ",...";
        break;
      }
      if (!first) out += ',';
      first = false;
      if (is_object) out += nlohmann::json(it.key()).dump() + ':';
      describe_into(*it, depth - 1, budget, out);
    }
  }
  out += is_object ? '}' : ']';
}
}  // namespace

std::string describe_value(const nlohmann::json& value) {
  std::string text;
  describe_into(value, 8, 64, text);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

JsonReader::JsonReader(const nlohmann::json& doc, std::string pointer) : doc_(doc), pointer_(std::move(pointer)) {
  if (!doc_.is_object()) {
    status_ = Status::invalid(pointer_.empty() ? "/" : pointer_, "must be a JSON object, got " + describe_value(doc_));
  }
}

std::string JsonReader::pointer_of(const std::string& key) const { return pointer_ + "/" + json_pointer_token(key); }

void JsonReader::fail(const std::string& key, const std::string& message) {
  if (status_.is_ok()) status_ = Status::invalid(pointer_of(key), message);
}

const nlohmann::json* JsonReader::find(const char* key) {
  if (failed()) return nullptr;
  seen_.insert(key);
  auto it = doc_.find(key);
  return it == doc_.end() ? nullptr : &*it;
}

static std::string range_rule(double min, double max, bool min_open) {
  std::ostringstream os;
  os.precision(17);
  os << "must be a finite number " << (min_open ? "> " : ">= ") << min;
  if (std::isfinite(max)) os << " and <= " << max;
  return os.str();
}

void JsonReader::number(const char* key, double& out, double min, double max, bool min_open) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_number()) return fail(key, range_rule(min, max, min_open) + ", got " + describe_value(*v));
  double x = v->get<double>();
  bool below = min_open ? !(x > min) : !(x >= min);
  if (!std::isfinite(x) || below || !(x <= max)) {
    return fail(key, range_rule(min, max, min_open) + ", got " + describe_value(*v));
  }
  out = x;
}

void JsonReader::number_or_word(const char* key, double& out, double min, double max, const char* word, bool& is_word) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (v->is_string() && v->get<std::string>() == word) {
    is_word = true;
    return;
  }
  if (!v->is_number())
    return fail(key, range_rule(min, max, false) + " or \"" + word + "\", got " + describe_value(*v));
  is_word = false;
  number(key, out, min, max, false);
}

void JsonReader::optional_number(const char* key, std::optional<double>& out, double min, double max, bool min_open) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (v->is_null()) {
    out.reset();
    return;
  }
  double x = 0;
  number(key, x, min, max, min_open);
  if (!failed()) out = x;
}

void JsonReader::integer(const char* key, std::int64_t& out, std::int64_t min, std::int64_t max) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  std::string rule = "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (v->is_number_float()) {
    // JSON (and JSON Schema's "integer") does not tell 50 from 50.0 or 5e1: accept an integral
    // float in range, as the schema does.
    double x = v->get<double>();
    if (!std::isfinite(x) || x != std::floor(x) || x < static_cast<double>(min) || x > static_cast<double>(max) ||
        x >= 9223372036854775808.0) {
      return fail(key, rule + ", got " + describe_value(*v));
    }
    out = static_cast<std::int64_t>(x);
    return;
  }
  if (!v->is_number_integer()) return fail(key, rule + ", got " + describe_value(*v));
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(max)) {
    return fail(key, rule + ", got " + describe_value(*v));
  }
  std::int64_t x = v->get<std::int64_t>();
  if (x < min || x > max) return fail(key, rule + ", got " + describe_value(*v));
  out = x;
}

void JsonReader::integer(const char* key, int& out, int min, int max) {
  std::int64_t wide = out;
  integer(key, wide, min, max);
  out = static_cast<int>(wide);
}

void JsonReader::boolean(const char* key, bool& out) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_boolean()) return fail(key, "must be true or false, got " + describe_value(*v));
  out = v->get<bool>();
}

void JsonReader::string(const char* key, std::string& out, std::size_t max_length) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_string()) return fail(key, "must be a string, got " + describe_value(*v));
  const auto& s = v->get_ref<const std::string&>();
  // Length in Unicode code points (JSON Schema's maxLength), not UTF-8 bytes.
  std::size_t code_points = 0;
  for (unsigned char c : s) code_points += (c & 0xC0) != 0x80;
  if (s.empty() || code_points > max_length) {
    return fail(key, "must be a non-empty string of at most " + std::to_string(max_length) + " characters");
  }
  out = s;
}

void JsonReader::choice(const char* key, const std::string& allowed,
                        const std::function<bool(const std::string&)>& choose) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_string() || !choose(v->get<std::string>())) {
    fail(key, "must be one of " + allowed + ", got " + describe_value(*v));
  }
}

void JsonReader::object(const char* key, const std::function<void(JsonReader&)>& read) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  JsonReader child(*v, pointer_of(key));
  if (!child.failed()) read(child);
  Status s = child.finish();
  if (!s.is_ok() && status_.is_ok()) status_ = s;
}

void JsonReader::number_array(const char* key, double* out, int length, double min, double max, bool min_open) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_array() || static_cast<int>(v->size()) != length) {
    return fail(key, "must be an array of " + std::to_string(length) + " numbers, got " + describe_value(*v));
  }
  for (int i = 0; i < length; ++i) {
    const auto& e = (*v)[static_cast<std::size_t>(i)];
    double x = e.is_number() ? e.get<double>() : NAN;
    bool below = min_open ? !(x > min) : !(x >= min);
    if (!e.is_number() || !std::isfinite(x) || below || !(x <= max)) {
      if (status_.is_ok()) {
        status_ = Status::invalid(pointer_of(key) + "/" + std::to_string(i),
                                  range_rule(min, max, min_open) + ", got " + describe_value(e));
      }
      return;
    }
    out[i] = x;
  }
}

Status JsonReader::finish() {
  if (failed()) return status_;
  for (auto it = doc_.begin(); it != doc_.end(); ++it) {
    if (!seen_.count(it.key())) {
      return Status::invalid(pointer_of(it.key()), "unknown key (not part of the schema)");
    }
  }
  return status_;
}

}  // namespace pdsfem::io
