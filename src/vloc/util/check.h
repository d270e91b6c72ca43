#pragma once

// VLOC_CHECK(cond) << "message": aborts with file:line when an invariant is broken, in release
// builds too. Not for expected failures: those return a Status (util/status.h).

#include <sstream>

namespace vloc::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  [[noreturn]] ~CheckFailure();
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;

  template <typename T>
  CheckFailure& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

// Lets the macro be used as an expression statement with a streamed message.
struct Voidify {
  void operator&(const CheckFailure&) {}
};

}  // namespace vloc::internal

#define VLOC_CHECK(condition)                  \
  (condition) ? (void)0                        \
              : ::vloc::internal::Voidify() &  \
                    ::vloc::internal::CheckFailure(__FILE__, __LINE__, #condition)

#define VLOC_CHECK_EQ(a, b) VLOC_CHECK((a) == (b)) << (a) << " vs " << (b) << " "
#define VLOC_CHECK_LT(a, b) VLOC_CHECK((a) < (b)) << (a) << " vs " << (b) << " "
#define VLOC_CHECK_LE(a, b) VLOC_CHECK((a) <= (b)) << (a) << " vs " << (b) << " "
#define VLOC_CHECK_GT(a, b) VLOC_CHECK((a) > (b)) << (a) << " vs " << (b) << " "
#define VLOC_CHECK_GE(a, b) VLOC_CHECK((a) >= (b)) << (a) << " vs " << (b) << " "
