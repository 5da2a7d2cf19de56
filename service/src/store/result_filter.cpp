// The result filter grammar (see result_filter.h): a small hand-written tokenizer over a fixed
// field table. The table is the whitelist: each entry gives the SQL column and the value type.
#include "store/result_filter.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "store/job_state.h"

namespace pdsfem::service {
namespace {

enum class Kind { kReal, kInteger, kText, kState };

struct Field {
  const char* name;
  const char* column;
  Kind kind;
};

constexpr Field kFields[] = {
    {"impactor.diameter", "j.impactor_diameter", Kind::kReal},
    {"impactor.velocity", "j.impactor_velocity", Kind::kReal},
    {"impactor.edge_distance", "j.impactor_edge_distance", Kind::kReal},
    {"impactor.density", "j.impactor_density", Kind::kReal},
    {"mesh.fine_spacing", "j.mesh_fine_spacing", Kind::kReal},
    {"mesh.coarse_spacing", "j.mesh_coarse_spacing", Kind::kReal},
    {"plate.size.x", "j.plate_x", Kind::kReal},
    {"plate.size.y", "j.plate_y", Kind::kReal},
    {"plate.size.z", "j.plate_z", Kind::kReal},
    {"job.id", "j.id", Kind::kInteger},
    {"job.state", "j.state", Kind::kState},
    {"job.key", "j.key", Kind::kText},
    // A job may belong to several campaigns: the operator applies to any of them.
    {"campaign", "j.id IN (SELECT job_id FROM campaign_jobs WHERE campaign_id {op} ?)", Kind::kInteger},
    {"result.peak_force", "r.peak_force", Kind::kReal},
    {"result.hertz_peak_force", "r.hertz_peak_force", Kind::kReal},
    {"result.contact_time", "r.contact_time", Kind::kReal},
    {"result.broken_facets", "r.broken_facets", Kind::kInteger},
    {"result.crack_area", "r.crack_area", Kind::kReal},
    {"result.morphology", "r.morphology", Kind::kText},
    {"result.wall_time", "r.wall_time", Kind::kReal},
    {"result.nodes", "r.nodes", Kind::kInteger},
    {"result.steps", "r.steps", Kind::kInteger},
    {"result.state_hash", "r.state_hash", Kind::kText},
};

constexpr std::size_t kMaxTerms = 32;
constexpr std::size_t kMaxLength = 4096;

const Field* find_field(const std::string& name) {
  for (const Field& f : kFields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

// A number as JSON writes one: -?digits[.digits][(e|E)[+-]digits]. No space, "+", "0x", "inf",
// "nan" or a NUL inside (strtod alone would take some of these, and stop at a NUL).
bool is_plain_number(const std::string& t) {
  std::size_t i = 0, n = t.size();
  auto digits = [&] {
    std::size_t start = i;
    while (i < n && t[i] >= '0' && t[i] <= '9') ++i;
    return i > start;
  };
  if (i < n && t[i] == '-') ++i;
  if (!digits()) return false;
  if (i < n && t[i] == '.') {
    ++i;
    if (!digits()) return false;
  }
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == n;
}

// Operators longest first, so that ">=" is not read as ">" followed by "=".
constexpr const char* kOperators[] = {"!=", "<=", ">=", "=", "<", ">"};

Result<SqlValue> parse_value(const Field& field, const std::string& text, const std::string& term) {
  if (field.kind == Kind::kText) return SqlValue(text);
  if (field.kind == Kind::kState) {
    if (!is_job_state(text)) return Status::invalid("filter", "'" + term + "': unknown job state '" + text + "'");
    return SqlValue(text);
  }
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (!is_plain_number(text) || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    return Status::invalid("filter", "'" + term + "': " + field.name + " needs a number, got '" + text + "'");
  }
  if (field.kind == Kind::kInteger) {
    if (v != std::floor(v) || std::fabs(v) > 9.0e15) {
      return Status::invalid("filter", "'" + term + "': " + field.name + " needs an integer, got '" + text + "'");
    }
    return SqlValue(static_cast<std::int64_t>(v));
  }
  return SqlValue(v);
}

Status parse_term(const std::string& term, Filter& out) {
  for (const char* op : kOperators) {
    std::size_t at = term.find(op);
    if (at == std::string::npos) continue;
    // The first operator character in the term decides; a later one belongs to the value.
    std::size_t first = term.find_first_of("!<>=");
    if (at != first) continue;
    std::string name = term.substr(0, at), value = term.substr(at + std::char_traits<char>::length(op));
    const Field* field = find_field(name);
    if (!field) {
      std::string known;
      for (const std::string& f : filter_fields()) known += (known.empty() ? "" : ", ") + f;
      return Status::invalid("filter", "'" + term + "': unknown field '" + name + "' (fields: " + known + ")");
    }
    Result<SqlValue> v = parse_value(*field, value, term);
    if (!v) return v.status();
    std::string sql = field->column;
    std::size_t slot = sql.find("{op}");
    if (slot == std::string::npos)
      sql += std::string(" ") + op + " ?";
    else
      sql.replace(slot, 4, op);  // `op` comes from kOperators, never from the user
    add_condition(out, sql, {v.value()});
    return Status::ok();
  }
  return Status::invalid("filter", "'" + term + "': expected FIELD OP VALUE with OP one of = != < <= > >=");
}

}  // namespace

void add_condition(Filter& filter, const std::string& sql, std::vector<SqlValue> values) {
  filter.where = filter.where == "1" ? "(" + sql + ")" : filter.where + " AND (" + sql + ")";
  for (SqlValue& v : values) filter.values.push_back(std::move(v));
}

std::vector<std::string> filter_fields() {
  std::vector<std::string> names;
  for (const Field& f : kFields) names.emplace_back(f.name);
  return names;
}

Result<Filter> parse_filter(const std::string& text) {
  Filter filter;
  if (text.size() > kMaxLength) {
    return Status::invalid("filter", "longer than " + std::to_string(kMaxLength) + " characters");
  }
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return Status::invalid("filter", "a control character (NUL included) in the filter");
  }
  std::size_t start = 0, terms = 0;
  while (start <= text.size() && !text.empty()) {
    std::size_t comma = text.find(',', start);
    std::string term = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (++terms > kMaxTerms) return Status::invalid("filter", "more than " + std::to_string(kMaxTerms) + " terms");
    if (term.empty()) return Status::invalid("filter", "empty term (two commas, or a comma at an end)");
    Status s = parse_term(term, filter);
    if (!s) return s;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return filter;
}

}  // namespace pdsfem::service
