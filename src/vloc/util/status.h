#pragma once

// Status and Result<T>: the error channel for expected failures (I/O, parsing, configuration,
// model loading). Shaped like std::expected so it can be swapped for it later. Broken invariants
// use VLOC_CHECK instead (util/check.h).

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "vloc/util/check.h"

namespace vloc {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // bad flag, option or value
  kNotFound,         // missing file or entry
  kParseError,       // malformed file content
  kDataLoss,         // truncated or corrupt file
  kUnimplemented,
  kInternal,
  kCancelled,        // the run was asked to stop (a signal); what it did so far may be written
};

// Exit code of the vloc binary for a failed status: 2 for usage errors, 3 for input errors, 130
// for a cancelled run (the shell's code for SIGINT; vloc.cc gives 128 + the signal), 4 else.
int ExitCodeFor(StatusCode code);
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "not found: groundtruth.txt: no such file" style, one line.
  std::string ToString() const;

  // Prefixes the message with context, e.g. a file name: "seq.yaml: " + message.
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status ParseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
inline Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// A value or a failed Status. Accessing the value of a failed result aborts.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : storage_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    VLOC_CHECK(!std::get<Status>(storage_).ok()) << "Result built from an OK status";
  }

  bool ok() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return ok(); }

  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(storage_);
  }

  T& value() & { return Checked(); }
  const T& value() const& { return const_cast<Result*>(this)->Checked(); }
  T&& value() && { return std::move(Checked()); }
  T& operator*() & { return Checked(); }
  const T& operator*() const& { return const_cast<Result*>(this)->Checked(); }
  T* operator->() { return &Checked(); }
  const T* operator->() const { return &const_cast<Result*>(this)->Checked(); }

 private:
  T& Checked() {
    VLOC_CHECK(ok()) << "value() of a failed Result: " << std::get<Status>(storage_).ToString();
    return std::get<T>(storage_);
  }
  std::variant<T, Status> storage_;
};

}  // namespace vloc

// Returns the status from the enclosing function when it is not OK.
#define VLOC_RETURN_IF_ERROR(expr)            \
  do {                                        \
    ::vloc::Status vloc_status_ = (expr);     \
    if (!vloc_status_.ok()) return vloc_status_; \
  } while (false)

#define VLOC_CONCAT_INNER_(a, b) a##b
#define VLOC_CONCAT_(a, b) VLOC_CONCAT_INNER_(a, b)

// VLOC_ASSIGN_OR_RETURN(auto x, Foo()); declares x from a Result or returns its status.
#define VLOC_ASSIGN_OR_RETURN(lhs, expr) \
  VLOC_ASSIGN_OR_RETURN_IMPL_(VLOC_CONCAT_(vloc_result_, __LINE__), lhs, expr)
#define VLOC_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                \
  if (!tmp.ok()) return tmp.status();               \
  lhs = std::move(tmp).value()
