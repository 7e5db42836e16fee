#pragma once
// Errors of the core: each says what was expected and what came (field, bound, value).

#include <stdexcept>
#include <string>

namespace fivebar {

/// Base of every error the core throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter outside its domain. `field` is the dotted path in the parameter set
/// ("controller.D"), `bound` the violated condition ("> 0", "< anti_windup.T1").
class ParamError : public Error {
 public:
  ParamError(std::string field, std::string bound, std::string value, std::string detail = {})
      : Error(field + ": expected " + bound + ", got " + value +
              (detail.empty() ? "" : " (" + detail + ")")),
        field_(std::move(field)),
        bound_(std::move(bound)),
        value_(std::move(value)),
        detail_(std::move(detail)) {}
  const std::string& field() const { return field_; }
  const std::string& bound() const { return bound_; }
  const std::string& value() const { return value_; }
  /// Why the bound holds, or where the value came from ("eq. (14) needs 0 < T2 < T1").
  const std::string& detail() const { return detail_; }

 private:
  std::string field_, bound_, value_, detail_;
};

/// A pose that the kinematics cannot serve: out of reach, or too close to a singularity.
class KinematicsError : public Error {
 public:
  enum class Kind { OutOfReach, LegSingular, RodsAligned };
  KinematicsError(Kind kind, std::string what) : Error(std::move(what)), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

}  // namespace fivebar
