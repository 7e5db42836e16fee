#pragma once
// The result of decoding: a value, or the LinkError that says why there is none.

#include <utility>
#include <variant>

#include "core/link/error_code.hpp"

namespace fivebar::link {

template <typename T>
class Decoded {
 public:
  Decoded(T value) : state_(std::in_place_index<0>, std::move(value)) {}          // NOLINT
  Decoded(LinkError error) : state_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  /// Precondition: ok().
  const T& value() const& { return std::get<0>(state_); }
  T& value() & { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  /// Precondition: !ok().
  const LinkError& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, LinkError> state_;
};

}  // namespace fivebar::link
