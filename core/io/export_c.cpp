// The c export: one self-contained C99 header (only <math.h> and <stddef.h>) holding the
// parameter set, the discrete filters at Ts and a reference implementation of one controller
// sample that reproduces the core's blocks operation for operation (GlawcLoop, TextbookLoop in
// core/control/anti_windup.cpp, the position loop of core/control/controller.cpp).
#include <cctype>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "core/io/export.hpp"
#include "core/io/export_detail.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::export_detail {
namespace {

std::string lit(double v) {
  const std::string s = exactLiteral(v);
  return s[0] == '-' ? "(" + s + ")" : s;
}

std::string arrayInit(const std::vector<double>& c) {
  std::string s = "{";
  for (size_t i = 0; i < c.size(); ++i) s += (i ? ", " : "") + exactLiteral(c[i]);
  return s + "}";
}

/// An option's code macro: the prefix and the option's name in capitals.
std::string codeMacro(std::string prefix, const std::string& option) {
  for (char c : option) prefix += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return prefix;
}

std::string modeMacro(AwMode m) {
  return codeMacro("FIVEBAR_AW_", name(m));
}

void define(std::ostringstream& o, const std::string& name, const std::string& value,
            const std::string& comment) {
  std::string line = "#define " + name + " " + value;
  if (line.size() < 48)
    line.resize(48, ' ');
  else
    line += ' ';
  if (line.size() + comment.size() + 6 > 100) {  // keep the header within 100 columns
    while (!line.empty() && line.back() == ' ') line.pop_back();
    o << "/* " << comment << " */\n" << line << "\n";
  } else {
    o << line << "/* " << comment << " */\n";
  }
}

void array(std::ostringstream& o, const std::string& decl, const std::vector<double>& c,
           const std::string& comment) {
  const std::string init = arrayInit(c);
  const std::string one = decl + " = " + init + ";  /* " + comment + " */";
  if (one.size() <= 100)
    o << one << "\n";
  else
    o << decl << " = /* " << comment << " */\n    " << init << ";\n";
}

void filterArrays(std::ostringstream& o, const std::string& name, const std::string& upper,
                  const DiscreteTf& d, const std::string& what, const std::string& unit_b) {
  if (d.b.size() != d.a.size() || d.a.empty() || d.a.size() > 4)
    throw std::logic_error("c export: filter " + name + " has an unexpected order");
  const size_t n = d.a.size();
  o << "/* " << what << " */\n";
  define(o, "FIVEBAR_" + upper + "_ORDER", std::to_string(n - 1), "n: b[0..n], a[0..n]");
  const std::string decl = "static const double fivebar_" + name;
  array(o, decl + "_b[" + std::to_string(n) + "]", d.b, unit_b);
  array(o, decl + "_a[" + std::to_string(n) + "]", d.a, "1, a[0] = 1");
  o << "\n";
}

// The reference implementation: fixed text, parameterized only through the macros and arrays
// written before it. Its source is resources/export/fivebar_aw_reference.c, embedded at build time
// (cmake/EmbedFile.cmake) without the note for its readers; the header's closing is written here,
// so that the file is balanced on its own and compiles when #included after the definitions.
#include "fivebar_aw_reference.inc"

const char* const kHeaderEnd =
    "\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* FIVEBAR_CONTROLLER_H */\n";

}  // namespace

std::string cHeader(const ParamSet& p) {
  const ExportDesign d = exportDesign(p);
  const AntiWindupParams& aw = p.anti_windup;
  const bool be = d.discretization == Discretization::BackwardEuler;
  std::ostringstream o;
  o << "/* fivebar_controller.h: a FIVEBAR anti-windup controller, exported by the FIVEBAR "
       "Anti-Windup\n"
       " * Studio (fivebar export --format c). Self-contained C99: needs only <math.h> and "
       "<stddef.h>.\n"
       " *\n"
       " * Export format version "
    << kExportFormatVersion
    << ". Parameter set hash (SHA-256 of its canonical JSON):\n"
       " *   "
    << paramsHash(p)
    << "\n"
       " * Units: SI (m, s, m/s, m/s^2, N m); each value's unit stands beside it.\n"
       " * Equation numbers: Wobbe, Nguyen, Schumacher, anti-windup for the FIVEBAR parallel "
       "robot.\n"
       " *\n"
       " * Per Cartesian axis, after exact linearization (eq. 9) the plant is u -> xdot = 1/((T_el "
       "s + 1) s)\n"
       " * (eq. 10), controlled by the cascade of eq. (11) with the parameters of eq. (12):\n"
       " *   position loop  xdot_cmd = xdot_ref + K_pos (x_ref - x),  K_pos = V2 (T_R s + 1)/(T_L "
       "s + 1)\n"
       " *   velocity loop  e = xdot_cmd - xdot,                      K_vel = V1 (T_I s + 1)/(T_I "
       "s)\n"
       " *   anti-windup    utilde = a_ff + K_vel (e + K_A (v - utilde)),  v = sat(u)   (eq. 13c, "
       "K_D = 0)\n"
       " *                  K_A realizes P = (T2 s + 1)/(T1 s) (eq. 14); awcs: u = utilde; awca "
       "(eq. 18, 19,\n"
       " *                  25): u_k = utilde_k, u_i = utilde_i + gamma(i,k) (v_k - utilde_k) for "
       "the\n"
       " *                  saturated axis k.\n"
       " * The filters run at Ts ("
    << (be ? "backward Euler, s = (1 - z^-1)/Ts" : "Tustin, s = (2/Ts)(1 - z^-1)/(1 + z^-1)")
    << ") in direct form II\n"
       " * transposed; the algebraic loop u = f(sat(u)) is solved exactly every sample.\n"
       " *\n"
       " * Use, every Ts:\n"
       " *   static fivebar_controller ctl;   fivebar_controller_init(&ctl, NULL);   (once)\n"
       " *   double u_max[2], u[2], v[2];     fivebar_u_max_static(u_max);\n"
       " *   k = fivebar_controller_step(&ctl, x_ref, xd_ref, xdd_ref, x, xd, u_max, u, v);\n"
       " *   then the torque of eq. (9) from v with the robot's model.\n"
       " * Or only the velocity loop: fivebar_aw_init(&aw, NULL); then every Ts\n"
       " *   k = fivebar_aw_step(&aw, e, a_ff, u_max, xd_ref, u, v);\n"
       " * With the path-speed governor (docs/governor.md; the equations and the use stand before\n"
       " * fivebar_gov_config): evaluate the nominal trajectory at tau = fivebar_gov_tau(&gov), "
       "then\n"
       " *   fivebar_gov_reference(&gov, x, xd, xdd, x_ref, xd_ref, xdd_ref);   (before the step)\n"
       " *   fivebar_gov_update(&gov, u, u_max, fivebar_gov_error(x_ref, x));  (after it)\n"
       " */\n"
       "#ifndef FIVEBAR_CONTROLLER_H\n#define FIVEBAR_CONTROLLER_H\n\n"
       "#include <math.h>\n#include <stddef.h>\n\n"
       "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n";
  define(o, "FIVEBAR_EXPORT_FORMAT_VERSION", std::to_string(kExportFormatVersion),
         "format of this header");
  o << "#define FIVEBAR_PARAMS_HASH \"" << paramsHash(p) << "\"\n\n";

  o << "/* ---- codes of the options ---- */\n";
  // The codes are the modes' order in the name table (core/params/enums.hpp).
  for (const AwMode m : allModes())
    define(o, modeMacro(m), std::to_string(static_cast<int>(m)),
           "anti_windup.mode \"" + name(m) + "\"");
  define(o, "FIVEBAR_GAMMA_REST_ZERO", "0",
         "gamma = 0 while the reference rests (eq. 18 footnote)");
  define(o, "FIVEBAR_GAMMA_REST_LAST", "1", "the last direction of motion while it rests");
  define(o, "FIVEBAR_K_SELECT_OVERLOAD", "0", "both saturate: k = largest |u_i|/u_max,i");
  define(o, "FIVEBAR_K_SELECT_DOMINANT", "1", "both saturate: k = largest |xdot_ref,i|");
  define(o, "FIVEBAR_DISC_TUSTIN", "0", "s = (2/Ts)(1 - z^-1)/(1 + z^-1)");
  define(o, "FIVEBAR_DISC_BACKWARD_EULER", "1", "s = (1 - z^-1)/Ts");
  define(o, "FIVEBAR_FILTER_MAX_ORDER", "3", "K_A is third order");
  // The codes are the methods' order in the name table (core/params/enums.hpp).
  for (const GovernorMethod m : {GovernorMethod::Online, GovernorMethod::Lookahead})
    define(o, codeMacro("FIVEBAR_GOV_", name(m)), std::to_string(static_cast<int>(m)),
           "governor.method \"" + name(m) + "\"");
  o << "\n/* ---- continuous parameters ---- */\n";
  define(o, "FIVEBAR_D", lit(p.controller.D), "1      damping of the cascade, eq. (12)");
  define(o, "FIVEBAR_T_EL", lit(p.controller.T_el), "s      inverter delay, eq. (10)");
  define(o, "FIVEBAR_TS", lit(p.controller.Ts), "s      sample time");
  define(o, "FIVEBAR_V1", lit(d.axis.c.V1), "1/s    K_vel gain, eq. (12)");
  define(o, "FIVEBAR_T_I", lit(d.axis.c.T_I), "s      K_vel reset time, eq. (12)");
  define(o, "FIVEBAR_V2", lit(d.axis.c.V2), "1/s    K_pos gain, eq. (12)");
  define(o, "FIVEBAR_T_R", lit(d.axis.c.T_R), "s      K_pos lead time, eq. (12)");
  define(o, "FIVEBAR_T_L", lit(d.axis.c.T_L), "s      K_pos lag time, eq. (12)");
  define(o, "FIVEBAR_T1", lit(aw.T1), "s      P = (T2 s + 1)/(T1 s), eq. (14)");
  define(o, "FIVEBAR_T2", lit(aw.T2), "s      eq. (14), 0 < T2 < T1");
  define(o, "FIVEBAR_LV_INF", lit(d.axis.LvInf()), "1      L_v(inf) = 1 - T2/T1, eq. (14)");
  define(o, "FIVEBAR_T_T", lit(aw.T_t), "s      back-calculation tracking time");
  define(o, "FIVEBAR_GAMMA_MAX", lit(aw.gamma_max), "1      |gamma(i,k)| clip, eq. (18)");
  define(o, "FIVEBAR_U_MAX_0", lit(p.saturation.u_max[0]), "m/s^2  saturation bound of x");
  define(o, "FIVEBAR_U_MAX_1", lit(p.saturation.u_max[1]), "m/s^2  saturation bound of y");
  define(o, "FIVEBAR_SATURATION_TORQUE", p.saturation.mode == SaturationMode::Torque ? "1" : "0",
         "1: u_max is the shape of eq. (24)'s box s*u_max, s per sample from tau_max");
  define(o, "FIVEBAR_TAU_MAX_0", lit(p.robot.tau_max[0]),
         "N m    torque limit of motor 1, eq. (24)");
  define(o, "FIVEBAR_TAU_MAX_1", lit(p.robot.tau_max[1]),
         "N m    torque limit of motor 2, eq. (24)");
  define(o, "FIVEBAR_VELOCITY_FEEDFORWARD", p.controller.velocity_feedforward ? "1" : "0",
         "xdot_ref into the velocity loop");
  define(o, "FIVEBAR_ACCELERATION_FEEDFORWARD", p.controller.acceleration_feedforward ? "1" : "0",
         "xddot_ref into u");
  define(o, "FIVEBAR_MODE", modeMacro(aw.mode), "anti_windup.mode");
  o << "#define FIVEBAR_MODE_NAME \"" << aw.mode << "\"\n";
  define(o, "FIVEBAR_GAMMA_REST",
         aw.gamma_rest == GammaRest::Zero ? "FIVEBAR_GAMMA_REST_ZERO" : "FIVEBAR_GAMMA_REST_LAST",
         "anti_windup.gamma_rest \"" + name(aw.gamma_rest) + "\"");
  define(
      o, "FIVEBAR_K_SELECT",
      aw.k_select == KSelect::Dominant ? "FIVEBAR_K_SELECT_DOMINANT" : "FIVEBAR_K_SELECT_OVERLOAD",
      "anti_windup.k_select \"" + name(aw.k_select) + "\"");

  const GovernorParams& g = p.governor;
  o << "\n/* ---- the path-speed governor (docs/governor.md): fivebar_gov_* below ---- */\n";
  define(o, "FIVEBAR_GOV_ENABLED", g.enabled ? "1" : "0", "governor.enabled");
  define(o, "FIVEBAR_GOV_METHOD", codeMacro("FIVEBAR_GOV_", name(g.method)),
         "governor.method \"" + name(g.method) + "\"");
  define(o, "FIVEBAR_GOV_RESERVE", lit(g.reserve), "1      lookahead: share of u_max for feedback");
  define(o, "FIVEBAR_GOV_SDDOT_MAX", lit(g.sddot_max), "1/s    |d sdot / dt| bound");
  define(o, "FIVEBAR_GOV_SDOT_MIN", lit(g.sdot_min), "1      the slowest path speed");
  define(o, "FIVEBAR_GOV_GAIN_SAT", lit(g.gain_sat), "1      online: per unit saturation depth");
  define(o, "FIVEBAR_GOV_GAIN_ERR", lit(g.gain_err), "1/m    online: per m of position error");
  define(o, "FIVEBAR_GOV_ERROR_FREE", lit(g.error_free), "m      online: error not counted");

  o << "\n/* ---- discrete filters at Ts: H(z) = (b[0] + b[1] z^-1 + ... + b[n] z^-n)/(a[0] + a[1] "
       "z^-1 + ...)\n"
       " * discretized by "
    << (be ? "backward Euler, s = (1 - z^-1)/Ts" : "Tustin, s = (2/Ts)(1 - z^-1)/(1 + z^-1)")
    << " ---- */\n";
  define(o, "FIVEBAR_DISCRETIZATION", std::string("\"") + name(d.discretization) + "\"",
         "controller.discretization");
  define(o, "FIVEBAR_DISCRETIZATION_CODE",
         be ? "FIVEBAR_DISC_BACKWARD_EULER" : "FIVEBAR_DISC_TUSTIN", "the same as a code");
  filterArrays(o, "k_vel", "K_VEL", d.kvel,
               "K_vel = V1 (T_I s + 1)/(T_I s), eq. (11): velocity error (m/s) -> u (m/s^2)",
               "1/s");
  filterArrays(o, "k_pos", "K_POS", d.kpos,
               "K_pos = V2 (T_R s + 1)/(T_L s + 1), eq. (11): position error (m) -> xdot_cmd (m/s)",
               "1/s");
  filterArrays(
      o, "k_a", "K_A", d.ka,
      "K_A realizing eq. (14) with K_D = 0 (eq. 13c, 13d):\n"
      " * K_A = N(s)/(V1 (T_el s + 1)(T2 s + 1)(T_I s + 1)),\n"
      " * N(s) = T1 V1 + T_I (T1 V1 - 1) s + T_I (T1 - T_el - T2) s^2 + T_I T_el (T1 - T2) s^3:\n"
      " * v - utilde (m/s^2) -> velocity-error correction (m/s)",
      "s");
  define(o, "FIVEBAR_AW_L0", lit(d.l0),
         "1  feedthrough of utilde = r + l0 v: g/(1 + g), g = b0(K_vel) b0(K_A)");
  o << "\n"
    << std::string_view(kFivebarAwReferenceC, sizeof(kFivebarAwReferenceC) - 1) << kHeaderEnd;
  return o.str();
}

}  // namespace fivebar::export_detail
