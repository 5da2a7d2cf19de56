// The filter grammar of GET /jobs and GET /results, and of `pdsfem results --filter`:
//   filter := term ("," term)* ;  term := FIELD OP VALUE ;  OP := = | != | < | <= | > | >=
// FIELD is one of a fixed list (parameters: impactor.diameter, impactor.velocity, ...; job
// fields: job.state, campaign; result fields: result.peak_force, ...). Each field maps to a
// column chosen here, and each value becomes a bound SQL parameter: user text never reaches the
// SQL string, so a filter cannot inject SQL.
#pragma once

#include <string>
#include <vector>

#include "pdsfem/status.h"
#include "store/sqlite_db.h"

namespace pdsfem::service {

struct Filter {
  std::string where = "1";       // SQL over jobs j LEFT JOIN results r, with ? placeholders
  std::vector<SqlValue> values;  // bound to the placeholders in order
};

// Parses `text`; errors name the term and the rule. `pointer` prefixes error fields.
Result<Filter> parse_filter(const std::string& text);
// ANDs one more condition with its values (for query parameters such as ?state=).
void add_condition(Filter& filter, const std::string& sql, std::vector<SqlValue> values);
// The fields a filter may name, for error messages and documentation.
std::vector<std::string> filter_fields();

}  // namespace pdsfem::service
