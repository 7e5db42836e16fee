#pragma once
// Export of a parameter set for real controllers (issue 7), and import of the re-readable
// formats. Formats (docs/export.md):
//   json    the studio's parameter file (toJson) plus a sibling key "export" with the export
//           metadata (format version, units, hash) and the derived design (eq. 11, 12, 14 and
//           the discrete filters at Ts). paramsFromJson would reject the extra key, so the
//           importer checks it against the imported set and strips it.
//   yaml    a ROS 2 parameter file (fivebar_controller: ros__parameters: ...): the same tree,
//           with the nested arrays (robot.A, robot.masses, scenario.segments) flattened into
//           parallel arrays. Written by hand, read with yaml-cpp (see export_yaml.cpp).
//   c       one self-contained C99 header: the parameters, the discrete coefficients and a
//           reference implementation of one controller sample (static inline, fivebar_*).
//   octave  a .m script (control package): continuous and discrete transfer functions, the
//           coefficient check against c2d, and the Nyquist loci of eq. (15), (16).
// Every export carries kExportFormatVersion, the units and paramsHash of the set it came from.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/control/design.hpp"
#include "core/control/transfer_function.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

inline constexpr int kExportFormatVersion = 1;

/// json | c | octave | yaml.
const std::vector<std::string>& exportFormats();

/// The export of `p` in `format`; validates p first. Throws ParamError ("format") for an
/// unknown format and for an invalid set (the field named).
std::string exportParams(const ParamSet& p, const std::string& format);

/// Reads an export (or a plain parameter file) back, validated like any parameter file.
/// Throws ParamError naming the field (the dotted path of the parameter set, e.g.
/// "anti_windup.T2", or "export.params_hash" when the set differs from the one exported).
ParamSet importParams(const std::string& text, const std::string& format);

/// What a real controller needs beyond the parameter set: eq. (12) and the filters at Ts.
struct ExportDesign {
  AxisDesign axis;  ///< eq. (10)-(14): T_el, cascade, T1, T2
  Discretization discretization = Discretization::Tustin;
  double Ts = 0;
  DiscreteTf kvel, kpos, ka;  ///< K_vel, K_pos (eq. 11), K_A (eq. 13c, 14 with K_D = 0)
  /// Feedthrough of the discrete algebraic loop utilde = r + l0 v: l0 = g/(1 + g),
  /// g = b0(K_vel) b0(K_A) (exactly as the core's GLAWC block computes it).
  double l0 = 0;
};
ExportDesign exportDesign(const ParamSet& p);

/// The "export" object of the json and yaml formats for p (format, version, params_hash,
/// units, design).
nlohmann::json exportMetadata(const ParamSet& p);

/// The unit of each exported quantity, by dotted path ("controller.Ts" -> "s"); arrays are
/// named without index ("robot.masses.m" -> "kg").
const std::vector<std::pair<std::string, std::string>>& exportUnits();

/// Shortest text that reads back as exactly v, always with a '.' or an exponent (so that C,
/// Octave and YAML see a floating-point literal): 25 -> "25.0", 1e-05 -> "1.0e-05".
std::string exactLiteral(double v);

// ---- the ROS 2 parameter file (exposed for the tests) ---------------------------------------

/// The ROS 2 parameter file of a JSON tree of the studio's format (with the "export" key):
/// nested arrays flattened into parallel arrays, a unit comment after each value, and
/// `header_comment` as "# " lines on top.
std::string yamlFromTree(const nlohmann::json& tree, const std::string& header_comment);
/// The inverse: parses a ROS 2 parameter file with yaml-cpp (typing scalars as ROS 2 does, see
/// export_yaml.cpp) and rebuilds the nested arrays. Throws ParamError naming the field and the
/// line (or "yaml line N").
/// `lines` (if given) receives the line of every parameter path read, in the file's flattened
/// ROS shape ("controller.Ts", "robot.masses.m[2]").
/// A text longer than kMaxYamlBytes is refused before it is parsed: yaml-cpp's scanner holds
/// every token of a flow collection before it hands out the first (about 100 bytes of memory
/// and 1 us per byte of a long `[1, 1, ...]`), so the 16 MiB of the other readers would cost
/// 1.6 GiB and 18 s; 2 MiB holds a ROS 2 file of some 50 000 segments.
nlohmann::json treeFromYaml(const std::string& text, std::map<std::string, int>* lines = nullptr);
inline constexpr std::size_t kMaxYamlBytes = 2u << 20;

}  // namespace fivebar
