#pragma once

#include <string>
#include <utility>

namespace slamlab {

// Outcome of a filter operation. A numerical failure (a covariance that lost positive
// definiteness, a failed factorization) is reported through this, never by assert or NaN.
class Status {
 public:
  static Status ok() { return Status(); }
  static Status failure(std::string reason) { return Status(std::move(reason)); }

  bool is_ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const std::string& reason() const { return reason_; }

 private:
  Status() = default;
  explicit Status(std::string reason) : ok_(false), reason_(std::move(reason)) {}
  bool ok_ = true;
  std::string reason_;
};

}  // namespace slamlab
