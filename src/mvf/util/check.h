// Error tiers of mvfusion (docs/architecture.md, Conventions):
//   CHECK(cond)        a bug in mvfusion: logs and aborts.
//   THROW_CHECK(cond)  a caller passed a bad argument: throws InternalCheckError (an
//                      std::invalid_argument) carrying file:line and the failed condition.
//   std::optional / status enums for expected failures (in the algorithms).
//   std::runtime_error with the path and problem for bad external data (io/).
#pragma once

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvf {

// What THROW_CHECK throws: a bug (a caller broke a precondition), never bad input. what() is
// "file:line: check failed: condition (message)"; the CLI shows users description() and the
// file's name, and says that it is a bug to report.
class InternalCheckError : public std::invalid_argument {
 public:
  InternalCheckError(const std::string& location, const std::string& description)
      : std::invalid_argument(location + ": " + description), location_(location), description_(description) {}
  const std::string& location() const { return location_; }        // source file and line
  const std::string& description() const { return description_; }  // "check failed: ..."

 private:
  std::string location_, description_;
};

}  // namespace mvf

namespace mvf::internal {

[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);
[[noreturn]] void ThrowCheckFailed(const char* file, int line, const char* condition,
                                   const std::string& message);

// Collects an optional message streamed after a failed check.
class CheckMessage {
 public:
  template <typename T>
  CheckMessage& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }
  std::string str() const { return stream_.str(); }

 private:
  std::ostringstream stream_;
};

}  // namespace mvf::internal

#define MVF_INTERNAL_CHECK_IMPL(handler, condition, ...)                                   \
  do {                                                                                     \
    if (!(condition)) {                                                                    \
      ::mvf::internal::handler(__FILE__, __LINE__, #condition,                             \
                               (::mvf::internal::CheckMessage() __VA_ARGS__).str());       \
    }                                                                                      \
  } while (false)

// CHECK(x); or CHECK_MSG(x, << "detail " << value). Where glog is included first (through
// Ceres) its CHECK, which also aborts, is kept.
#ifndef CHECK
#define CHECK(condition) MVF_INTERNAL_CHECK_IMPL(CheckFailed, condition, )
#endif
#define CHECK_MSG(condition, stream) MVF_INTERNAL_CHECK_IMPL(CheckFailed, condition, stream)
#define THROW_CHECK(condition) MVF_INTERNAL_CHECK_IMPL(ThrowCheckFailed, condition, )
#define THROW_CHECK_MSG(condition, stream) \
  MVF_INTERNAL_CHECK_IMPL(ThrowCheckFailed, condition, stream)
// THROW_CHECK_OPTIONS(options): an options struct (util/options.h) that its caller should have
// checked passes its Check(), else InternalCheckError with the check's message.
#define THROW_CHECK_OPTIONS(options)                                     \
  do {                                                                   \
    std::string mvf_internal_why;                                        \
    THROW_CHECK_MSG((options).Check(&mvf_internal_why), << mvf_internal_why); \
  } while (false)
