#pragma once
// Internals of core/io/export.cpp shared by its generator files (not a public interface).

#include <string>

#include <nlohmann/json.hpp>

#include "core/params/param_set.hpp"

namespace fivebar::export_detail {

/// The C99 header (export_c.cpp).
std::string cHeader(const ParamSet& p);
/// The Octave script (export_octave.cpp).
std::string octaveScript(const ParamSet& p);
/// The unit of a dotted path, or "" (export.cpp).
std::string unitOf(const std::string& path);
/// Shortened JSON text of a value for error messages.
std::string show(const nlohmann::json& v);

}  // namespace fivebar::export_detail
