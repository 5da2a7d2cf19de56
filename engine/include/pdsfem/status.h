// Errors as values at every input and I/O boundary of the engine. A Status names what went wrong
// (a code), where (a JSON pointer into the input, or a path), and why (the rule and the value), so
// the command line and the daemon can show it to a user without knowing the engine's internals.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace pdsfem {

enum class ErrorCode {
  kOk = 0,
  kInvalidInput,  // the user's input breaks a rule: exit status 2, HTTP 4xx
  kIoError,       // a file could not be read or written
  kCorrupt,       // a file was read but fails its checksum or format
  kUnsupported,   // a valid request this build cannot serve
  kInternal,      // a bug or an unexpected failure
  kInterrupted,   // stopped on request (SIGTERM/SIGINT); state was saved
};

class Status {
 public:
  Status() = default;
  Status(ErrorCode code, std::string message, std::string field = {})
      : code_(code), message_(std::move(message)), field_(std::move(field)) {}

  static Status ok() { return {}; }
  static Status invalid(std::string field, std::string message) {
    return {ErrorCode::kInvalidInput, std::move(message), std::move(field)};
  }
  static Status io(std::string message) { return {ErrorCode::kIoError, std::move(message)}; }
  static Status corrupt(std::string message) { return {ErrorCode::kCorrupt, std::move(message)}; }
  static Status internal(std::string message) { return {ErrorCode::kInternal, std::move(message)}; }

  bool is_ok() const { return code_ == ErrorCode::kOk; }
  explicit operator bool() const { return is_ok(); }
  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // JSON pointer of the offending field ("/impactor/velocity"), empty when not about a field.
  const std::string& field() const { return field_; }
  // "field: message" for people.
  std::string to_string() const { return field_.empty() ? message_ : field_ + ": " + message_; }
  // Exit status of the command line: 0 ok, 2 bad input, 1 otherwise (DESIGN.md "Interfaces").
  int exit_code() const {
    return is_ok() ? 0 : code_ == ErrorCode::kInvalidInput ? 2 : code_ == ErrorCode::kInterrupted ? 3 : 1;
  }

 private:
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
  std::string field_;
};

// A value or the Status that explains why there is none.
template <typename T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}          // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design

  bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace pdsfem
