// The octave export: a .m script for GNU Octave's control package. It builds the continuous
// transfer functions (eq. 10, 11, 13c, 14), the discrete ones by c2d(..., 'tustin'), holds
// the studio's discrete coefficients as literals and checks both against each other, and plots
// the Nyquist loci of eq. (16): -L_v of the linear and the anti-windup loop and -1/N(u) of the
// saturation (eq. 15).
#include <sstream>

#include "core/io/export.hpp"
#include "core/io/export_detail.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::export_detail {
namespace {

std::string row(const std::vector<double>& c) {
  std::string s = "[";
  for (size_t i = 0; i < c.size(); ++i) s += (i ? ", " : "") + exactLiteral(c[i]);
  return s + "]";
}

const char* const kFunctions = R"M(
% ---- checks (functions of this script) ----
function err = fivebar_check_literal(name, Kc, b, a, Ts, method)
  % The literal H(z) (b, a ascending in z^-1) against K(s) at the discretization's s(z).
  w = logspace(-1, log10(0.9 * pi / Ts), 400);
  z = exp(1i * w * Ts);
  if strcmp(method, 'tustin')
    sz = (2 / Ts) * (z - 1) ./ (z + 1);
  else
    sz = (z - 1) ./ (z * Ts);
  end
  [num, den] = tfdata(Kc, 'v');
  Hc = polyval(num, sz) ./ polyval(den, sz);
  Hd = polyval(fliplr(b), 1 ./ z) ./ polyval(fliplr(a), 1 ./ z);
  err = max(abs(Hd - Hc) ./ abs(Hc));
  printf('%-6s literal coefficients vs K(s(z)) (%s): max relative difference %.3g\n', ...
         name, method, err);
  if !(err < 1e-8)
    error('fivebar: %s: the literal coefficients do not discretize K(s)', name);
  end
end

function err = fivebar_check_c2d(name, Kc, b, a, Ts)
  % The control package's c2d(K, Ts, 'tustin') against the literal coefficients.
  Kd = c2d(Kc, Ts, 'tustin');
  [nd, dd] = tfdata(Kd, 'v');
  nd = nd / dd(1);
  dd = dd / dd(1);
  w = logspace(-1, log10(0.9 * pi / Ts), 400);
  z = exp(1i * w * Ts);
  Hd = polyval(fliplr(b), 1 ./ z) ./ polyval(fliplr(a), 1 ./ z);
  Hc2d = polyval(nd, z) ./ polyval(dd, z);
  err = max(abs(Hc2d - Hd) ./ abs(Hd));
  if numel(nd) == numel(b) && numel(dd) == numel(a)
    cerr = max(abs([nd - b, dd - a])) / max(abs([b, a]));
    printf('%-6s c2d(''tustin''): b = %s, a = %s; coefficients differ by %.3g (relative)\n', ...
           name, mat2str(nd, 17), mat2str(dd, 17), cerr);
  else
    printf('%-6s c2d(''tustin'') returned another order (%d/%d)\n', ...
           name, numel(nd) - 1, numel(dd) - 1);
  end
  printf('%-6s c2d(''tustin'') vs literal: max relative difference of H(z) %.3g\n', name, err);
  if !(err < 1e-6)
    error('fivebar: %s: c2d and the literal coefficients differ', name);
  end
end
)M";

}  // namespace

std::string octaveScript(const ParamSet& p) {
  const ExportDesign d = exportDesign(p);
  const AntiWindupParams& aw = p.anti_windup;
  const bool be = d.discretization == Discretization::BackwardEuler;
  std::ostringstream o;
  o << "% fivebar_params.m: a FIVEBAR anti-windup parameter set for GNU Octave (control package),\n"
       "% exported by the FIVEBAR Anti-Windup Studio (fivebar export --format octave).\n"
       "% Export format version "
    << kExportFormatVersion
    << "; parameter set hash (SHA-256 of its canonical JSON):\n"
       "%   "
    << paramsHash(p)
    << "\n"
       "% Units: SI (m, s, m/s^2), beside each value. Equation numbers: the FIVEBAR anti-windup "
       "paper.\n"
       "% Run: octave --no-gui -q --no-history fivebar_params.m  (FIVEBAR_PLOT_FILE=loci.png saves "
       "the\n"
       "% Nyquist plot, FIVEBAR_NO_PLOT=1 skips it). It stops with an error if a coefficient check "
       "fails.\n"
       "1;  % a script file that defines functions\n"
       "pkg load control\n\n"
       "fivebar_export_format_version = "
    << kExportFormatVersion
    << ";\n"
       "fivebar_params_hash = '"
    << paramsHash(p)
    << "';\n\n"
       "% ---- continuous parameters ----\n"
       "D = "
    << exactLiteral(p.controller.D)
    << ";  % 1, damping of the cascade, eq. (12)\n"
       "T_el = "
    << exactLiteral(p.controller.T_el)
    << ";  % s, inverter delay, eq. (10)\n"
       "Ts = "
    << exactLiteral(p.controller.Ts)
    << ";  % s, sample time\n"
       "V1 = "
    << exactLiteral(d.axis.c.V1)
    << ";  % 1/s, eq. (12)\n"
       "T_I = "
    << exactLiteral(d.axis.c.T_I)
    << ";  % s, eq. (12)\n"
       "V2 = "
    << exactLiteral(d.axis.c.V2)
    << ";  % 1/s, eq. (12)\n"
       "T_R = "
    << exactLiteral(d.axis.c.T_R)
    << ";  % s, eq. (12)\n"
       "T_L = "
    << exactLiteral(d.axis.c.T_L)
    << ";  % s, eq. (12)\n"
       "T1 = "
    << exactLiteral(aw.T1)
    << ";  % s, eq. (14)\n"
       "T2 = "
    << exactLiteral(aw.T2)
    << ";  % s, eq. (14), 0 < T2 < T1\n"
       "u_max = "
    << row({p.saturation.u_max[0], p.saturation.u_max[1]})
    << ";  % m/s^2, saturation bounds\n"
       "saturation_mode = '"
    << p.saturation.mode
    << "';  % static | torque (eq. 24)\n"
       "aw_mode = '"
    << aw.mode
    << "';  % anti_windup.mode\n"
       "gamma_rest = '"
    << aw.gamma_rest
    << "';  % eq. (18): zero | last\n"
       "k_select = '"
    << aw.k_select
    << "';  % overload | dominant\n"
       "gamma_max = "
    << exactLiteral(aw.gamma_max)
    << ";  % 1, |gamma(i,k)| clip, eq. (18)\n"
       "T_t = "
    << exactLiteral(aw.T_t)
    << ";  % s, back-calculation tracking time\n"
       "discretization = '"
    << d.discretization
    << "';\n\n"
       "% ---- continuous transfer functions ----\n"
       "s = tf('s');\n"
       "G_P = 1 / ((T_el * s + 1) * s);                 % eq. (10): u -> xdot\n"
       "K_vel = V1 * (T_I * s + 1) / (T_I * s);         % eq. (11)\n"
       "K_pos = V2 * (T_R * s + 1) / (T_L * s + 1);     % eq. (11)\n"
       "% K_A realizing eq. (14) with K_D = 0 (eq. 13c, 13d)\n"
       "K_A = (T_I * T_el * (T1 - T2) * s^3 + T_I * (T1 - T_el - T2) * s^2 + T_I * (T1 * V1 - 1) * "
       "s + T1 * V1) / ...\n"
       "      (V1 * (T_el * s + 1) * (T2 * s + 1) * (T_I * s + 1));\n"
       "P = (T2 * s + 1) / (T1 * s);                    % eq. (14)\n"
       "L_v_aw = 1 - P;                                 % eq. (14): -((T2 - T1) s + 1)/(T1 s)\n"
       "L_v_lin = -K_vel * G_P;                         % K_A = K_D = 0, eq. (13c)\n"
       "L_v_ka = 1 - (1 + K_vel * G_P) / (1 + K_vel * K_A);  % eq. (13c) with the realized K_A\n\n"
       "% ---- the studio's discrete coefficients at Ts ("
    << (be ? "backward Euler, s = (1 - z^-1)/Ts" : "Tustin, s = (2/Ts)(1 - z^-1)/(1 + z^-1)")
    << "),\n"
       "% H(z) = (b(1) + b(2) z^-1 + ...)/(a(1) + a(2) z^-1 + ...) ----\n"
       "K_vel_b = "
    << row(d.kvel.b)
    << ";  % 1/s\n"
       "K_vel_a = "
    << row(d.kvel.a)
    << ";\n"
       "K_pos_b = "
    << row(d.kpos.b)
    << ";  % 1/s\n"
       "K_pos_a = "
    << row(d.kpos.a)
    << ";\n"
       "K_A_b = "
    << row(d.ka.b)
    << ";  % s\n"
       "K_A_a = "
    << row(d.ka.a)
    << ";\n"
       "l0 = "
    << exactLiteral(d.l0)
    << ";  % 1, feedthrough of the algebraic loop: g/(1 + g), g = K_vel_b(1) K_A_b(1)\n"
    << kFunctions
    << "\n"
       "% ---- the checks ----\n"
       "fivebar_check_literal('K_vel', K_vel, K_vel_b, K_vel_a, Ts, discretization);\n"
       "fivebar_check_literal('K_pos', K_pos, K_pos_b, K_pos_a, Ts, discretization);\n"
       "fivebar_check_literal('K_A', K_A, K_A_b, K_A_a, Ts, discretization);\n"
       "% c2d of the control package knows Tustin (not backward Euler): the discrete ones it "
       "builds\n"
       "K_vel_d = c2d(K_vel, Ts, 'tustin');\n"
       "K_pos_d = c2d(K_pos, Ts, 'tustin');\n"
       "K_A_d = c2d(K_A, Ts, 'tustin');\n"
       "if strcmp(discretization, 'tustin')\n"
       "  fivebar_check_c2d('K_vel', K_vel, K_vel_b, K_vel_a, Ts);\n"
       "  fivebar_check_c2d('K_pos', K_pos, K_pos_b, K_pos_a, Ts);\n"
       "  fivebar_check_c2d('K_A', K_A, K_A_b, K_A_a, Ts);\n"
       "end\n"
       "g = K_vel_b(1) * K_A_b(1);\n"
       "printf('l0 = g/(1 + g): literal %.17g, from the coefficients %.17g\\n', l0, g / (1 + g));\n"
       "if abs(l0 - g / (1 + g)) > 1e-12\n"
       "  error('fivebar: l0 does not belong to the coefficients');\n"
       "end\n\n"
       "% ---- Nyquist loci (eq. 16): -L_v(jw) and -1/N(u) (eq. 15); eq. (20): the MIMO design "
       "keeps\n"
       "% the single-axis eigenvalues, so one locus stands for every axis ----\n"
       "w = logspace(0, log10(pi / Ts), 3000);  % rad/s, up to the Nyquist frequency\n"
       "[re_lin, im_lin] = nyquist(-L_v_lin, w);\n"
       "[re_aw, im_aw] = nyquist(-L_v_aw, w);\n"
       "[re_ka, im_ka] = nyquist(-L_v_ka, w);\n"
       "re_lin = re_lin(:); im_lin = im_lin(:); re_aw = re_aw(:); im_aw = im_aw(:);\n"
       "dev = max(abs(complex(re_ka(:), im_ka(:)) - complex(re_aw, im_aw)) ./ abs(complex(re_aw, "
       "im_aw)));\n"
       "printf('-L_v from the realized K_A (eq. 13c) vs eq. (14): max relative difference "
       "%.3g\\n', dev);\n"
       "if !(dev < 1e-6)\n"
       "  error('fivebar: K_A does not realize eq. (14)');\n"
       "end\n"
       "r = 1 ./ logspace(0, 2, 400);                    % u_max/u, u = the saturation's input "
       "amplitude\n"
       "N = (2 / pi) * (asin(r) + r .* sqrt(1 - r.^2));  % eq. (15)\n"
       "minus_inv_N = -1 ./ N;                            % from -1 (u = u_max) to -100 (u = 100 "
       "u_max)\n"
       "printf('anti-windup: min Re{-L_v} = %.6g (eq. 14: (T2 - T1)/T1 = %.6g > -1, no "
       "intersection with -1/N)\\n', ...\n"
       "       min(re_aw), (T2 - T1) / T1);\n"
       "if isempty(getenv('FIVEBAR_NO_PLOT')) && !isempty(available_graphics_toolkits())\n"
       "  plot_file = getenv('FIVEBAR_PLOT_FILE');\n"
       "  if isempty(plot_file)\n"
       "    fig = figure();\n"
       "  else\n"
       "    fig = figure('visible', 'off');\n"
       "  end\n"
       "  plot(re_lin, im_lin, 'r', re_aw, im_aw, 'b', minus_inv_N, zeros(size(minus_inv_N)), 'k', "
       "'linewidth', 2);\n"
       "  axis([-6, 2, -4, 4]);\n"
       "  grid on;\n"
       "  xlabel('Re');\n"
       "  ylabel('Im');\n"
       "  legend('-L_v linear (K_A = 0)', '-L_v anti-windup (eq. 14)', '-1/N(u) (eq. 15)', "
       "'location', 'southwest');\n"
       "  title('FIVEBAR velocity loop: Nyquist loci, harmonic balance eq. (16)');\n"
       "  if !isempty(plot_file)\n"
       "    print(fig, plot_file, '-dpng');\n"
       "    printf('Nyquist plot written to %s\\n', plot_file);\n"
       "  end\n"
       "else\n"
       "  disp('no plot (FIVEBAR_NO_PLOT set or no graphics toolkit): the loci are computed "
       "only');\n"
       "end\n"
       "disp('fivebar: the coefficients agree');\n";
  return o.str();
}

}  // namespace fivebar::export_detail
