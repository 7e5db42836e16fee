// The c export: the header compiles as strict C99, and its reference implementation matches the
// core's anti-windup block (makeVelocityLoop) and the controller's cascade sample by sample.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/control/anti_windup.hpp"
#include "core/control/governor.hpp"
#include "core/io/export.hpp"
#include "core/params/param_json.hpp"
#include "core/sim/simulator.hpp"
#include "tests/io/export_helpers.hpp"

namespace fivebar {
namespace {

namespace fs = std::filesystem;
using test::quote;
using test::shell;

const char* const kCFlags = "-std=c99 -Wall -Wextra -Werror -pedantic";

// The driver: commands on stdin, one output line per sample with %.17g (exact for doubles).
//   aw MODE GAMMA_REST K_SELECT N, then N lines e0 e1 a_ff0 a_ff1 u_max0 u_max1 xd_ref0 xd_ref1
//   ctl MODE N, then N lines x_ref(2) xd_ref(2) xdd_ref(2) x(2) xd(2) u_max(2)
//   cfg: the exported configuration
//   grid D Ts: the governor's lookahead grid (count, h)
//   gov METHOD MODE COUNT H N: the governed cascade (METHOD: the exported one's code). COUNT lines
//   xd(2) xdd(2) motion of the path
//     on the grid (lookahead; the profile is printed as one line "z ..."), then N lines
//     x(2) xd(2) xdd(2) (the nominal reference at the governed tau) x(2) xd(2) u_max(2); per
//     sample: tau x_ref(2) xd_ref(2) xdd_ref(2) sdot u(2) v(2) k
const char* const kDriver = R"C(#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fivebar_controller.h"

static int rd(double* x, int n) {
  int i;
  for (i = 0; i < n; ++i)
    if (scanf("%lf", &x[i]) != 1) return 0;
  return 1;
}

static void pr(double x) { printf(" %.17g", x); }

static void prTf(const fivebar_tf* tf) {
  int i;
  printf(" %d", tf->order);
  for (i = 0; i <= tf->order; ++i) pr(tf->b[i]);
  for (i = 0; i <= tf->order; ++i) pr(tf->a[i]);
}

int main(void) {
  char cmd[16];
  while (scanf("%15s", cmd) == 1) {
    if (strcmp(cmd, "aw") == 0) {
      int mode, gr, ks;
      long n, j;
      fivebar_aw_config cfg;
      fivebar_aw_state s;
      if (scanf("%d %d %d %ld", &mode, &gr, &ks, &n) != 4) return 2;
      fivebar_aw_config_default(&cfg);
      cfg.mode = mode;
      cfg.gamma_rest = gr;
      cfg.k_select = ks;
      fivebar_aw_init(&s, &cfg);
      for (j = 0; j < n; ++j) {
        double in[8], u[2], v[2];
        int k;
        if (!rd(in, 8)) return 3;
        k = fivebar_aw_step(&s, in, in + 2, in + 4, in + 6, u, v);
        printf("%d", k);
        pr(u[0]); pr(u[1]); pr(v[0]); pr(v[1]); pr(s.gamma[0]); pr(s.gamma[1]);
        printf("\n");
      }
    } else if (strcmp(cmd, "ctl") == 0) {
      int mode;
      long n, j;
      fivebar_aw_config cfg;
      fivebar_controller c;
      if (scanf("%d %ld", &mode, &n) != 2) return 2;
      fivebar_aw_config_default(&cfg);
      cfg.mode = mode;
      fivebar_controller_init(&c, &cfg);
      for (j = 0; j < n; ++j) {
        double in[12], u[2], v[2];
        int k;
        if (!rd(in, 12)) return 3;
        k = fivebar_controller_step(&c, in, in + 2, in + 4, in + 6, in + 8, in + 10, u, v);
        printf("%d", k);
        pr(u[0]); pr(u[1]); pr(v[0]); pr(v[1]); pr(c.aw.gamma[0]); pr(c.aw.gamma[1]);
        printf("\n");
      }
    } else if (strcmp(cmd, "cfg") == 0) {
      fivebar_aw_config cfg;
      fivebar_pos_state pos;
      double um[2];
      fivebar_aw_config_default(&cfg);
      fivebar_pos_init(&pos);
      fivebar_u_max_static(um);
      printf("%d %d %d %d %d %d", cfg.mode, cfg.gamma_rest, cfg.k_select, cfg.backward_euler,
             pos.velocity_feedforward, FIVEBAR_ACCELERATION_FEEDFORWARD);
      pr(cfg.gamma_max); pr(cfg.V1); pr(cfg.T_I); pr(cfg.Ts); pr(cfg.T_t);
      pr(FIVEBAR_D); pr(FIVEBAR_T_EL); pr(FIVEBAR_V2); pr(FIVEBAR_T_R); pr(FIVEBAR_T_L);
      pr(FIVEBAR_T1); pr(FIVEBAR_T2); pr(um[0]); pr(um[1]); pr(FIVEBAR_AW_L0);
      prTf(&cfg.k_vel);
      prTf(&cfg.k_a);
      prTf(&pos.kpos[0].tf);
      printf(" %s %s %s %d\n", FIVEBAR_MODE_NAME, FIVEBAR_DISCRETIZATION, FIVEBAR_PARAMS_HASH,
             FIVEBAR_EXPORT_FORMAT_VERSION);
    } else if (strcmp(cmd, "grid") == 0) {
      double D, Ts, h = 0;
      long count;
      if (scanf("%lf %lf", &D, &Ts) != 2) return 2;
      count = fivebar_gov_grid(D, Ts, &h);
      printf("%ld", count);
      pr(h);
      printf("\n");
    } else if (strcmp(cmd, "govbad") == 0) {
      /* bad arguments are refused, not run: grid counts, then the init and profile codes */
      fivebar_gov_config gc;
      fivebar_gov_state g;
      double h = 0, z[2] = {0, 0}, xd[4] = {0, 0, 0, 0};
      fivebar_gov_config_default(&gc);
      gc.method = FIVEBAR_GOV_LOOKAHEAD;
      printf("%ld %ld %ld %ld", fivebar_gov_grid(-1.0, 2.5e-4, &h), fivebar_gov_grid(1.0, 0.0, &h),
             fivebar_gov_grid(sqrt(-1.0), 2.5e-4, &h), fivebar_gov_grid(0.0, 2.5e-4, &h));
      printf(" %d %d", fivebar_gov_init(&g, &gc, NULL, 0, 0.0), fivebar_gov_init(&g, &gc, z, 2, 0.0));
      printf(" %d %d\n", fivebar_gov_profile(&gc, 0, 1e-3, xd, xd, NULL, xd, z),
             fivebar_gov_profile(&gc, 2, -1.0, xd, xd, NULL, xd, z));
    } else if (strcmp(cmd, "gov") == 0) {
      int method, mode;
      long count, n, j, k;
      double h, um[2], *xd = NULL, *xdd = NULL, *z = NULL;
      int* motion = NULL;
      unsigned char* mask = NULL;
      fivebar_gov_config gc;
      fivebar_gov_state g;
      fivebar_aw_config cfg;
      fivebar_controller c;
      if (scanf("%d %d %ld %lf %ld", &method, &mode, &count, &h, &n) != 5) return 2;
      fivebar_gov_config_default(&gc); /* the exported set's governor */
      if (gc.method != method) return 8;
      if (count > 0) { /* the caller's buffers: the step itself allocates nothing */
        xd = malloc(2 * (size_t)count * sizeof *xd);
        xdd = malloc(2 * (size_t)count * sizeof *xdd);
        z = malloc((size_t)count * sizeof *z);
        motion = malloc((size_t)count * sizeof *motion);
        mask = malloc((size_t)count);
        if (!xd || !xdd || !z || !motion || !mask) return 5;
        for (k = 0; k < count; ++k)
          if (!rd(xd + 2 * k, 2) || !rd(xdd + 2 * k, 2) || scanf("%d", &motion[k]) != 1) return 3;
        fivebar_u_max_static(um);
        fivebar_gov_mark_overloaded(count, xdd, motion, um, mask);
        if (fivebar_gov_profile(&gc, count, h, xd, xdd, mask, um, z) != 0) return 6;
        printf("z");
        for (k = 0; k < count; ++k) pr(z[k]);
        printf("\n");
      }
      if (fivebar_gov_init(&g, &gc, z, count, h) != 0) return 7;
      fivebar_aw_config_default(&cfg);
      cfg.mode = mode;
      fivebar_controller_init(&c, &cfg);
      for (j = 0; j < n; ++j) {
        double in[12], xr[2], vr[2], ar[2], u[2], v[2];
        int kk;
        if (!rd(in, 12)) return 3;
        printf("%.17g", fivebar_gov_tau(&g));
        fivebar_gov_reference(&g, in, in + 2, in + 4, xr, vr, ar);
        kk = fivebar_controller_step(&c, xr, vr, ar, in + 6, in + 8, in + 10, u, v);
        pr(xr[0]); pr(xr[1]); pr(vr[0]); pr(vr[1]); pr(ar[0]); pr(ar[1]); pr(g.sdot);
        pr(u[0]); pr(u[1]); pr(v[0]); pr(v[1]);
        printf(" %d\n", kk);
        fivebar_gov_update(&g, u, in + 10, fivebar_gov_error(xr, in + 6));
      }
      free(xd);
      free(xdd);
      free(z);
      free(motion);
      free(mask);
    } else {
      return 4;
    }
  }
  return 0;
}
)C";

struct AwIn {
  Vec2 e, a_ff, u_max, xd_ref;
};
struct CtlIn {
  Vec2 x_ref, xd_ref, xdd_ref, x, xd, u_max;
};
struct Out {
  int k = -1;
  Vec2 u, v, gamma;
};

int modeCode(const std::string& m) {
  const auto& all = allModes();  // the header's FIVEBAR_AW_* follow this order
  return static_cast<int>(std::find(all.begin(), all.end(), parseEnum<AwMode>(m, "mode")) -
                          all.begin());
}

/// The exported header of a set, compiled into the driver.
class CDriver {
 public:
  CDriver(const ParamSet& p, const fs::path& dir) : dir_(dir) {
    test::writeText(dir / "fivebar_controller.h", exportParams(p, "c"));
    test::writeText(dir / "driver.c", kDriver);
    const std::string cmd = std::string("cc ") + kCFlags + " -O2 -o " + quote(dir / "driver") +
                            " " + quote(dir / "driver.c") + " -lm > " + quote(dir / "cc.log") +
                            " 2>&1";
    ok_ = shell(cmd) == 0;
    log_ = test::readText(dir / "cc.log");
  }
  bool ok() const { return ok_; }
  const std::string& log() const { return log_; }

  std::string run(const std::string& input) const {
    test::writeText(dir_ / "in.txt", input);
    const int rc = shell(quote(dir_ / "driver") + " < " + quote(dir_ / "in.txt") + " > " +
                         quote(dir_ / "out.txt"));
    EXPECT_EQ(rc, 0) << "driver failed on " << (dir_ / "in.txt");
    return test::readText(dir_ / "out.txt");
  }

  std::vector<Out> aw(const std::string& mode, const std::string& gamma_rest,
                      const std::string& k_select, const std::vector<AwIn>& in) const {
    std::ostringstream s;
    s.precision(17);
    s << "aw " << modeCode(mode) << " " << (gamma_rest == "zero" ? 0 : 1) << " "
      << (k_select == "dominant" ? 1 : 0) << " " << in.size() << "\n";
    for (const AwIn& a : in)
      s << a.e[0] << " " << a.e[1] << " " << a.a_ff[0] << " " << a.a_ff[1] << " " << a.u_max[0]
        << " " << a.u_max[1] << " " << a.xd_ref[0] << " " << a.xd_ref[1] << "\n";
    return parse(run(s.str()), in.size());
  }

  std::vector<Out> ctl(const std::string& mode, const std::vector<CtlIn>& in) const {
    std::ostringstream s;
    s.precision(17);
    s << "ctl " << modeCode(mode) << " " << in.size() << "\n";
    for (const CtlIn& c : in) {
      for (const Vec2* v : {&c.x_ref, &c.xd_ref, &c.xdd_ref, &c.x, &c.xd, &c.u_max})
        s << (*v)[0] << " " << (*v)[1] << " ";
      s << "\n";
    }
    return parse(run(s.str()), in.size());
  }

 private:
  static std::vector<Out> parse(const std::string& text, size_t n) {
    std::istringstream in(text);
    std::vector<Out> out;
    Out o;
    while (in >> o.k >> o.u[0] >> o.u[1] >> o.v[0] >> o.v[1] >> o.gamma[0] >> o.gamma[1])
      out.push_back(o);
    EXPECT_EQ(out.size(), n) << "the driver printed " << out.size() << " of " << n << " samples";
    return out;
  }
  fs::path dir_;
  bool ok_ = false;
  std::string log_;
};

/// The core's block fed the same inputs (the options by name, as the driver takes them).
std::vector<Out> coreAw(const ParamSet& p, const std::string& mode, const std::string& gamma_rest,
                        const std::string& k_select, const std::vector<AwIn>& in) {
  AntiWindupParams aw = p.anti_windup;
  aw.gamma_rest = parseEnum<GammaRest>(gamma_rest, "anti_windup.gamma_rest");
  aw.k_select = parseEnum<KSelect>(k_select, "anti_windup.k_select");
  const AxisDesign d(p.controller.D, p.controller.T_el, aw.T1, aw.T2);
  auto loop = makeVelocityLoop(parseEnum<AwMode>(mode, "anti_windup.mode"), d, aw, p.controller.Ts,
                               p.controller.discretization);
  std::vector<Out> out;
  for (const AwIn& a : in) {
    VelocityLoopInput vi;
    vi.e = a.e;
    vi.a_ff = a.a_ff;
    vi.u_max = a.u_max;
    vi.xd_ref = a.xd_ref;
    const VelocityLoopOutput vo = loop->step(vi);
    out.push_back({vo.k, vo.u, vo.v, vo.gamma});
  }
  return out;
}

struct Diff {
  double max_abs = 0;  ///< largest |C - core| over u, v, gamma
  size_t k_mismatch = 0, bad = 0;
  size_t first_bad = SIZE_MAX;
};

Diff compare(const std::vector<Out>& c, const std::vector<Out>& core) {
  Diff d;
  for (size_t n = 0; n < std::min(c.size(), core.size()); ++n) {
    bool bad = c[n].k != core[n].k;
    d.k_mismatch += bad;
    for (int i = 0; i < 2; ++i)
      for (const auto& [x, y] :
           {std::pair{c[n].u[i], core[n].u[i]}, std::pair{c[n].v[i], core[n].v[i]},
            std::pair{c[n].gamma[i], core[n].gamma[i]}}) {
        const double e = std::abs(x - y);
        d.max_abs = std::max(d.max_abs, e);
        if (!(e <= 1e-9 * std::max(1.0, std::abs(y)))) bad = true;
      }
    if (bad && d.first_bad == SIZE_MAX) d.first_bad = n;
    d.bad += bad;
  }
  return d;
}

double g_maxDiff = 0;  // reported by the last test

void expectMatch(const std::vector<Out>& c, const std::vector<Out>& core, const std::string& what) {
  ASSERT_EQ(c.size(), core.size()) << what;
  const Diff d = compare(c, core);
  g_maxDiff = std::max(g_maxDiff, d.max_abs);
  EXPECT_EQ(d.bad, 0u) << what << ": " << d.bad << " samples differ beyond 1e-9 (" << d.k_mismatch
                       << " in k), first at sample " << d.first_bad;
  if (d.first_bad != SIZE_MAX) {
    const size_t n = d.first_bad;
    ADD_FAILURE() << what << " at " << n << ": C u = (" << c[n].u.transpose() << ") v = ("
                  << c[n].v.transpose() << ") k = " << c[n].k << "; core u = ("
                  << core[n].u.transpose() << ") v = (" << core[n].v.transpose()
                  << ") k = " << core[n].k;
  }
  std::cout << "[ c export ] " << what << ": " << c.size()
            << " samples, max |C - core| = " << d.max_abs << "\n";
}

/// A synthetic saturating sequence: both axes saturating, one, none; rests (xd_ref = 0) while
/// saturated; a reference along one axis only (gamma = 0) and nearly so (gamma at its clip);
/// varying bounds.
std::vector<AwIn> synthetic(double Ts) {
  static const double dir[12][2] = {{0.6, 0.3}, {0.6, 0.3},   {0, 0},      {-0.2, 0.5},
                                    {0, 0.4},   {0, 0},       {0.5, -0.5}, {0.3, 0.1},
                                    {0, 0},     {-0.4, -0.4}, {0.7, 0.03}, {0, 0}};
  static const double amp[12][2] = {{0.4, 0.3},  {0.05, 0.2}, {0.3, -0.3}, {0.5, 0.01},
                                    {0.02, 0.6}, {0.2, 0.25}, {0.3, -0.3}, {1e-3, 2e-3},
                                    {0.4, 0.4},  {-0.3, 0.2}, {0.05, 0.6}, {5e-4, 5e-4}};
  std::vector<AwIn> in;
  const double pi = std::acos(-1.0);
  for (int j = 0; j < 6000; ++j) {
    const double t = j * Ts;
    const int s = j / 500;
    const double ramp = std::sin(pi * (j % 500) / 500.0);
    AwIn a;
    a.xd_ref = Vec2(dir[s][0], dir[s][1]) * ramp;
    a.e = Vec2(amp[s][0] * std::sin(2 * pi * 7 * t), amp[s][1] * std::cos(2 * pi * 5 * t + 0.3));
    a.a_ff = Vec2(10 * std::sin(2 * pi * 3 * t), -8 * std::cos(2 * pi * 2 * t));
    a.u_max = Vec2(25 + 5 * std::sin(2 * pi * 1.5 * t), 20 + 4 * std::cos(2 * pi * 1.1 * t));
    in.push_back(a);
  }
  return in;
}

/// A closed-loop run of the paper scenario (ideal plant: the trace holds exactly what the
/// controller measured), as the cascade's inputs, the velocity loop's inputs and the outputs.
struct Recording {
  std::vector<CtlIn> ctl;
  std::vector<AwIn> aw;
  std::vector<Out> out;
};

Recording record(const ParamSet& p) {
  Simulation sim(p);
  sim.run();
  EXPECT_FALSE(sim.diverged()) << sim.divergeReason();
  const ExportDesign d = exportDesign(p);
  DiscreteFilter kpos[2] = {DiscreteFilter(d.kpos), DiscreteFilter(d.kpos)};
  Recording r;
  for (const Trace::Row& row : sim.trace().rows) {
    CtlIn c;
    c.x_ref = Vec2(row[kXref], row[kYref]);
    c.xd_ref = Vec2(row[kVxRef], row[kVyRef]);
    c.xdd_ref = Vec2(row[kAxRef], row[kAyRef]);
    c.x = Vec2(row[kX], row[kY]);
    c.xd = Vec2(row[kVx], row[kVy]);
    c.u_max = Vec2(row[kUmaxX], row[kUmaxY]);
    r.ctl.push_back(c);
    // The velocity loop's inputs as the controller forms them (eq. 11).
    AwIn a;
    for (int i = 0; i < 2; ++i) {
      const double xd_cmd = (p.controller.velocity_feedforward ? c.xd_ref[i] : 0.0) +
                            kpos[i].step(c.x_ref[i] - c.x[i]);
      a.e[i] = xd_cmd - c.xd[i];
    }
    a.a_ff = p.controller.acceleration_feedforward ? c.xdd_ref : Vec2::Zero();
    a.u_max = c.u_max;
    a.xd_ref = c.xd_ref;
    r.aw.push_back(a);
    r.out.push_back({static_cast<int>(row[kK]), Vec2(row[kUx], row[kUy]),
                     Vec2(row[kVxSat], row[kVySat]), Vec2(row[kGammaX], row[kGammaY])});
  }
  return r;
}

ParamSet paperSet(const std::string& mode, const std::string& disc) {
  ParamSet p;
  p.anti_windup.mode = parseEnum<AwMode>(mode, "anti_windup.mode");
  p.controller.discretization = parseEnum<Discretization>(disc, "controller.discretization");
  p.plant.type = PlantType::Ideal;
  p.scenario.builtin = ScenarioKind::Paper;
  p.scenario.speed_factor = 1.1;  // overload: part 2 saturates (the design note's 1.1x case)
  return p;
}

size_t count(const std::vector<Out>& o, const std::function<bool(size_t)>& f) {
  size_t n = 0;
  for (size_t j = 0; j < o.size(); ++j) n += f(j);
  return n;
}

TEST(ExportC, HeaderCompilesAsStrictC99) {
  ASSERT_TRUE(test::haveCommand("cc")) << "no C compiler (cc) on this machine";
  for (const std::string disc : {"tustin", "backward_euler"}) {
    ParamSet p;
    p.controller.discretization = parseEnum<Discretization>(disc, "controller.discretization");
    const fs::path dir = test::scratchDir() / disc;
    fs::create_directories(dir);
    const CDriver drv(p, dir);
    EXPECT_TRUE(drv.ok()) << "cc " << kCFlags << " failed:\n" << drv.log();
    // Only <math.h> and <stddef.h>.
    const std::string h = exportParams(p, "c");
    size_t includes = 0;
    for (size_t at = h.find("#include"); at != std::string::npos; at = h.find("#include", at + 1))
      ++includes;
    EXPECT_EQ(includes, 2u);
    EXPECT_NE(h.find("#include <math.h>\n#include <stddef.h>\n"), std::string::npos);
    // A translation unit that only includes it compiles too (no unused-static warning), as C++ as
    // well.
    test::writeText(dir / "only.c",
                    "#include \"fivebar_controller.h\"\nint main(void) { return 0; }\n");
    EXPECT_EQ(shell(std::string("cc ") + kCFlags + " -c -o " + quote(dir / "only.o") + " " +
                    quote(dir / "only.c") + " 2> " + quote(dir / "only.log")),
              0)
        << test::readText(dir / "only.log");
    if (test::haveCommand("c++")) {
      EXPECT_EQ(shell("c++ -x c++ -std=c++17 -Wall -Wextra -Werror -pedantic -fsyntax-only " +
                      quote(dir / "only.c") + " 2> " + quote(dir / "cxx.log")),
                0)
          << test::readText(dir / "cxx.log");
    }
  }
}

// The reference implementation's source: resources/export/fivebar_aw_reference.c, embedded by the
// build (cmake/EmbedFile.cmake) from the line after its note for readers.
const fs::path kReferenceFile =
    fs::path(FIVEBAR_SOURCE_DIR) / "resources" / "export" / "fivebar_aw_reference.c";
const char* const kReferenceMarker = "the export starts on the next line";  // core/CMakeLists.txt

/// The part of the reference file that the export embeds (empty if the marker is missing).
std::string referenceText() {
  const std::string f = test::readText(kReferenceFile);
  const size_t at = f.find(kReferenceMarker);
  if (at == std::string::npos) return {};
  const size_t eol = f.find('\n', at);
  return eol == std::string::npos ? std::string() : f.substr(eol + 1);
}

std::vector<ParamSet> referenceSets() {
  std::vector<ParamSet> sets(3);
  sets[1].controller.discretization = Discretization::BackwardEuler;
  sets[1].anti_windup.mode = AwMode::Awcs;
  sets[2].anti_windup.mode = AwMode::Vector;
  sets[2].saturation.mode = SaturationMode::Torque;
  sets[2].controller.velocity_feedforward = false;
  return sets;
}

TEST(ExportC, HeaderHoldsTheReferenceFileVerbatim) {
  const std::string ref = referenceText();
  ASSERT_GT(ref.size(), 1000u) << kReferenceFile << " lacks the marker \"" << kReferenceMarker
                               << "\" or the implementation after it";
  EXPECT_EQ(ref.rfind("/* ==== Reference implementation", 0), 0u) << "the note is exported";
  for (const ParamSet& p : referenceSets()) {
    const std::string h = exportParams(p, "c");
    const size_t at = h.find(ref);
    ASSERT_NE(at, std::string::npos) << "the header does not hold " << kReferenceFile;
    // The file comes last, after the set's definitions; only the closing of the header follows.
    EXPECT_EQ(h.substr(at + ref.size()),
              "\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* FIVEBAR_CONTROLLER_H */\n");
    EXPECT_EQ(h.find(kReferenceMarker), std::string::npos);
    EXPECT_NE(h.rfind("#define FIVEBAR_AW_L0 ", at), std::string::npos);
  }
}

// The file itself compiles as strict C99 (and C++), preceded by what the export writes before it:
// an #include of the source between the generated head and tail, so that a diagnostic names the
// file and line to fix in resources/export.
TEST(ExportC, ReferenceFileCompilesInTheGeneratedHeader) {
  ASSERT_TRUE(test::haveCommand("cc")) << "no C compiler (cc) on this machine";
  const std::string ref = referenceText();
  ASSERT_FALSE(ref.empty());
  const fs::path root = test::scratchDir();
  int n = 0;
  for (const ParamSet& p : referenceSets()) {
    const std::string h = exportParams(p, "c");
    const size_t at = h.find(ref);
    ASSERT_NE(at, std::string::npos);
    const fs::path dir = root / std::to_string(n++);
    fs::create_directories(dir);
    std::string unit = h.substr(0, at);
    unit += "#include \"" + kReferenceFile.string() + "\"\n";
    unit += h.substr(at + ref.size());
    unit += "int main(void) { return 0; }\n";
    test::writeText(dir / "unit.c", unit);
    EXPECT_EQ(shell(std::string("cc ") + kCFlags + " -c -o " + quote(dir / "unit.o") + " " +
                    quote(dir / "unit.c") + " 2> " + quote(dir / "cc.log")),
              0)
        << test::readText(dir / "cc.log");
    if (test::haveCommand("c++")) {
      EXPECT_EQ(shell("c++ -x c++ -std=c++17 -Wall -Wextra -Werror -pedantic -fsyntax-only " +
                      quote(dir / "unit.c") + " 2> " + quote(dir / "cxx.log")),
                0)
          << test::readText(dir / "cxx.log");
    }
  }
}

TEST(ExportC, HeaderHoldsTheSet) {
  ASSERT_TRUE(test::haveCommand("cc"));
  ParamSet p;
  p.anti_windup.mode = AwMode::Awcs;
  p.anti_windup.gamma_rest = GammaRest::Zero;
  p.anti_windup.k_select = KSelect::Dominant;
  p.anti_windup.gamma_max = 3.5;
  p.anti_windup.T1 = 8e-3;
  p.anti_windup.T2 = 1.5e-3;
  p.controller.discretization = Discretization::BackwardEuler;
  p.controller.velocity_feedforward = false;
  p.saturation.u_max = {21.0, 27.5};
  const fs::path dir = test::scratchDir();
  const CDriver drv(p, dir);
  ASSERT_TRUE(drv.ok()) << drv.log();
  std::istringstream in(drv.run("cfg\n"));
  int mode, gr, ks, be, vff, aff;
  in >> mode >> gr >> ks >> be >> vff >> aff;
  EXPECT_EQ(mode, modeCode("awcs"));
  EXPECT_EQ(gr, 0);
  EXPECT_EQ(ks, 1);
  EXPECT_EQ(be, 1);
  EXPECT_EQ(vff, 0);
  EXPECT_EQ(aff, 1);
  const ExportDesign d = exportDesign(p);
  // Exactly the core's values: the literals read back bit for bit.
  std::vector<double> expect{3.5,
                             d.axis.c.V1,
                             d.axis.c.T_I,
                             2.5e-4,
                             p.anti_windup.T_t,
                             p.controller.D,
                             1e-3,
                             d.axis.c.V2,
                             d.axis.c.T_R,
                             d.axis.c.T_L,
                             8e-3,
                             1.5e-3,
                             21.0,
                             27.5,
                             d.l0};
  for (size_t i = 0; i < expect.size(); ++i) {
    double v = 0;
    in >> v;
    EXPECT_EQ(v, expect[i]) << "value " << i;
  }
  for (const DiscreteTf* tf : {&d.kvel, &d.ka, &d.kpos}) {
    int order = -1;
    in >> order;
    ASSERT_EQ(order + 1, static_cast<int>(tf->b.size()));
    for (const auto* c : {&tf->b, &tf->a})
      for (double x : *c) {
        double v = 0;
        in >> v;
        EXPECT_EQ(v, x);
      }
  }
  std::string name, disc, hash;
  int version = 0;
  in >> name >> disc >> hash >> version;
  EXPECT_EQ(name, "awcs");
  EXPECT_EQ(disc, "backward_euler");
  EXPECT_EQ(hash, paramsHash(p));
  EXPECT_EQ(version, kExportFormatVersion);
}

TEST(ExportC, StepMatchesTheCoreSampleBySample) {
  ASSERT_TRUE(test::haveCommand("cc"));
  const fs::path root = test::scratchDir();
  for (const std::string disc : {"tustin", "backward_euler"}) {
    const ParamSet p = paperSet("awca", disc);
    const fs::path dir = root / disc;
    fs::create_directories(dir);
    const CDriver drv(p, dir);
    ASSERT_TRUE(drv.ok()) << drv.log();

    // (1) Realistic inputs: the per-sample e, a_ff, u_max, xd_ref of the paper scenario in awca.
    const Recording rec = record(p);
    ASSERT_GT(rec.aw.size(), 1000u);
    // The reconstruction is the controller's own: the core's block reproduces the trace.
    const Diff self = compare(
        coreAw(p, "awca", name(p.anti_windup.gamma_rest), name(p.anti_windup.k_select), rec.aw),
        rec.out);
    EXPECT_EQ(self.bad, 0u) << "the recorded inputs do not reproduce the run";
    const size_t saturated = count(rec.out, [&](size_t j) {
      return std::abs(rec.out[j].u[0]) > rec.aw[j].u_max[0] ||
             std::abs(rec.out[j].u[1]) > rec.aw[j].u_max[1];
    });
    EXPECT_GT(saturated, 200u) << "the recorded run hardly saturates";
    // (2) The synthetic sequence.
    const std::vector<AwIn> syn = synthetic(p.controller.Ts);

    for (const auto& [name, seq] :
         {std::pair{std::string("paper"), &rec.aw}, std::pair{std::string("synthetic"), &syn}}) {
      for (const std::string mode :
           {"linear", "saturated", "awcs", "clamping", "backcalc", "vector"})
        expectMatch(drv.aw(mode, "last", "overload", *seq),
                    coreAw(p, mode, "last", "overload", *seq), disc + " " + name + " " + mode);
      std::vector<std::vector<Out>> awca;
      for (const std::string gr : {"last", "zero"})
        for (const std::string ks : {"overload", "dominant"}) {
          awca.push_back(coreAw(p, "awca", gr, ks, *seq));
          expectMatch(drv.aw("awca", gr, ks, *seq), awca.back(),
                      disc + " " + name + " awca " + gr + "/" + ks);
        }
      if (name != "synthetic") continue;
      // The synthetic sequence reaches every branch of awca.
      const std::vector<Out>& o = awca[0];
      EXPECT_GT(count(o, [&](size_t j) { return o[j].k == 0; }), 50u);
      EXPECT_GT(count(o, [&](size_t j) { return o[j].k == 1; }), 50u);
      EXPECT_GT(count(o, [&](size_t j) { return o[j].k >= 0 && seq->at(j).xd_ref.norm() == 0.0; }),
                20u)
          << "no saturation while the reference rests";
      EXPECT_GT(count(o,
                      [&](size_t j) {
                        return std::abs(o[j].u[0]) > seq->at(j).u_max[0] &&
                               std::abs(o[j].u[1]) > seq->at(j).u_max[1];
                      }),
                50u)
          << "no sample with both axes saturated";
      EXPECT_GT(
          count(o, [&](size_t j) { return std::abs(o[j].gamma[0]) == p.anti_windup.gamma_max; }),
          0u)
          << "gamma never reaches its clip";
      const auto differ = [](const std::vector<Out>& a, const std::vector<Out>& b) {
        return count(a, [&](size_t j) { return a[j].k != b[j].k || a[j].u != b[j].u; });
      };
      EXPECT_GT(differ(awca[0], awca[1]), 0u) << "k_select makes no difference on this sequence";
      EXPECT_GT(differ(awca[0], awca[2]), 0u) << "gamma_rest makes no difference on this sequence";
    }
  }
  std::cout << "[ c export ] max sample-by-sample |C - core| over all runs: " << g_maxDiff << "\n";
  ::testing::Test::RecordProperty("max_abs_difference", std::to_string(g_maxDiff));
}

TEST(ExportC, CascadeStepMatchesTheControllerInClosedLoop) {
  ASSERT_TRUE(test::haveCommand("cc"));
  const fs::path root = test::scratchDir();
  for (const auto& [mode, disc] : {std::pair{"awca", "tustin"}, std::pair{"awcs", "tustin"},
                                   std::pair{"awca", "backward_euler"}}) {
    const ParamSet p = paperSet(mode, disc);
    const fs::path dir = root / (std::string(mode) + "_" + disc);
    fs::create_directories(dir);
    const CDriver drv(p, dir);
    ASSERT_TRUE(drv.ok()) << drv.log();
    const Recording rec = record(p);
    // The trace's u, v, k are the controller's (position loop, velocity loop, anti-windup).
    expectMatch(drv.ctl(mode, rec.ctl), rec.out, std::string("closed loop ") + mode + " " + disc);
  }
}

// The governed reference step (issue #15): severe at 2x, awca on the ideal plant (the trace holds
// exactly what the controller measured), with lookahead and online. The C computes the profile
// from the path sampled on its own grid and runs the governed cascade on the recorded
// measurements, fed the nominal reference at the core's governed tau; its tau, x_ref, xd_ref,
// xdd_ref, sdot, u, v and k (and the lookahead profile) are the core's, with exact equality.
TEST(ExportC, GovernedReferenceMatchesTheCoreBitForBit) {
  ASSERT_TRUE(test::haveCommand("cc"));
  const fs::path root = test::scratchDir();
  struct Case {
    ScenarioKind scenario;
    double speed;
    GovernorMethod method;
  };
  // paper at 1x: its first motion stays inside the u_max box, so the profile leaves it free.
  for (const auto& [scenario, speed, method] :
       {Case{ScenarioKind::Severe, 2.0, GovernorMethod::Lookahead},
        Case{ScenarioKind::Severe, 2.0, GovernorMethod::Online},
        Case{ScenarioKind::Paper, 1.0, GovernorMethod::Lookahead}}) {
    const std::string what =
        name(scenario) + " at " + exactLiteral(speed) + "x, governor " + name(method);
    ParamSet p;
    p.scenario.builtin = scenario;
    p.scenario.speed_factor = speed;
    p.plant.type = PlantType::Ideal;
    p.anti_windup.mode = AwMode::Awca;
    p.governor.enabled = true;
    p.governor.method = method;
    // Away from the defaults, so that the exported macros are the ones that count.
    // paper: a reserve large enough that the free first motion would be slowed if constrained.
    p.governor.reserve = scenario == ScenarioKind::Paper ? 0.5 : 0.25;
    p.governor.sddot_max = 15;
    p.governor.sdot_min = 0.08;
    p.governor.gain_sat = 5;
    p.governor.gain_err = 1500;
    p.governor.error_free = 2e-4;
    const fs::path dir = root / (name(scenario) + "_" + name(method));
    fs::create_directories(dir);
    const CDriver drv(p, dir);
    ASSERT_TRUE(drv.ok()) << drv.log();
    Simulation sim(p);
    sim.run();
    ASSERT_FALSE(sim.diverged()) << sim.divergeReason();
    const std::vector<Trace::Row>& rows = sim.trace().rows;
    const Trajectory traj = Trajectory::fromScenario(p.scenario);
    const double Ts = p.controller.Ts, D = traj.duration();
    const Governor core(p.governor, traj, Vec2(p.saturation.u_max[0], p.saturation.u_max[1]), Ts);
    std::ostringstream in;
    in.precision(17);
    // The path on the lookahead grid, as a controller samples its own trajectory.
    const SpeedProfile& prof = core.profile();
    const bool lookahead = method == GovernorMethod::Lookahead;
    if (lookahead) {
      std::istringstream g(drv.run("grid " + exactLiteral(D) + " " + exactLiteral(Ts) + "\n"));
      long count = 0;
      double h = 0;
      g >> count >> h;
      EXPECT_EQ(count, static_cast<long>(prof.z.size())) << "the grid's count";
      EXPECT_EQ(h, prof.h) << "the grid's step";
    }
    const size_t count = lookahead ? prof.z.size() : 0;
    in << "gov " << static_cast<int>(method) << " " << modeCode("awca") << " " << count << " "
       << prof.h << " " << rows.size() << "\n";
    std::size_t cursor = 0;
    for (size_t k = 0; k < count; ++k) {
      const Reference r = traj.eval(std::min(static_cast<double>(k) * prof.h, D), cursor);
      const bool rest = traj.segments()[static_cast<size_t>(r.segment)].kind == SegmentType::Rest;
      in << r.xd[0] << " " << r.xd[1] << " " << r.xdd[0] << " " << r.xdd[1] << " "
         << (rest ? -1 : r.segment) << "\n";
    }
    // The core's governor replayed on the run's inputs: its tau and the nominal reference there.
    Governor replay = core;
    std::vector<double> tau(rows.size());
    std::size_t c1 = 0, c2 = 0;
    for (size_t n = 0; n < rows.size(); ++n) {
      const Trace::Row& row = rows[n];
      const double t = static_cast<double>(n) * Ts;
      ASSERT_EQ(row[kT], t);
      tau[n] = replay.tau(t);
      const Reference nom = traj.eval(tau[n], c1);
      const Reference gr = replay.reference(t, c2);
      ASSERT_TRUE(gr.x == Vec2(row[kXref], row[kYref]) && gr.xd == Vec2(row[kVxRef], row[kVyRef]) &&
                  gr.xdd == Vec2(row[kAxRef], row[kAyRef]))
          << what << ": the replay does not reproduce the run at sample " << n;
      const Vec2 x(row[kX], row[kY]), u(row[kUx], row[kUy]), um(row[kUmaxX], row[kUmaxY]);
      for (const Vec2& v : {nom.x, nom.xd, nom.xdd, x, Vec2(row[kVx], row[kVy]), um})
        in << v[0] << " " << v[1] << " ";
      in << "\n";
      replay.update(t, u, um, (x - gr.x).norm());
    }
    std::istringstream out(drv.run(in.str()));
    if (scenario == ScenarioKind::Paper) {
      // The free motion: part 0's motion keeps z = 1 (the mask's other branch is exercised).
      const Trajectory::Segment& m0 = traj.partPath(0);
      const auto k0 = static_cast<size_t>(std::ceil(m0.t0 / prof.h)),
                 k1 = static_cast<size_t>(std::floor((m0.t0 + m0.T) / prof.h));
      ASSERT_LT(k0, k1);
      EXPECT_TRUE(std::all_of(prof.z.begin() + static_cast<long>(k0),
                              prof.z.begin() + static_cast<long>(k1),
                              [](double z) { return z == 1.0; }))
          << what << ": the first motion is slowed";
    }
    if (lookahead) {
      std::string tag;
      out >> tag;
      ASSERT_EQ(tag, "z");
      size_t differ = 0, first = SIZE_MAX;
      for (size_t k = 0; k < count; ++k) {
        double z = -1;
        out >> z;
        if (z != prof.z[k] && differ++ == 0) first = k;
      }
      EXPECT_EQ(differ, 0u) << what << ": the C profile differs from the core's at " << differ
                            << " of " << count << " points, first at " << first;
    }
    size_t differ = 0, first = SIZE_MAX, n = 0;
    double sdot_low = 1;
    for (; n < rows.size(); ++n) {
      const Trace::Row& row = rows[n];
      double tc = 0, sdot = 0, x[6], u[4];
      int k = -2;
      out >> tc;
      for (double& v : x) out >> v;
      out >> sdot;
      for (double& v : u) out >> v;
      out >> k;
      if (!out) break;
      const bool same = tc == tau[n] && x[0] == row[kXref] && x[1] == row[kYref] &&
                        x[2] == row[kVxRef] && x[3] == row[kVyRef] && x[4] == row[kAxRef] &&
                        x[5] == row[kAyRef] && sdot == row[kSdot] && u[0] == row[kUx] &&
                        u[1] == row[kUy] && u[2] == row[kVxSat] && u[3] == row[kVySat] &&
                        k == static_cast<int>(row[kK]);
      if (!same && differ++ == 0) first = n;
      sdot_low = std::min(sdot_low, sdot);
    }
    EXPECT_EQ(n, rows.size()) << what << ": the driver printed " << n << " samples";
    EXPECT_EQ(differ, 0u) << what << ": " << differ << " of " << rows.size()
                          << " samples differ from the core (exact equality), first at " << first;
    // The case is governed: the path speed drops and tau falls behind t.
    EXPECT_LT(sdot_low, scenario == ScenarioKind::Severe ? 0.8 : 1.0) << what;
    EXPECT_TRUE(replay.lagging()) << what;
    std::cout << "[ c export ] " << what << ": " << rows.size() << " samples"
              << (lookahead ? ", profile of " + std::to_string(count) + " points" : "")
              << ", lowest sdot " << sdot_low << ", " << differ << " differ\n";
  }
}

TEST(ExportC, GovernedStepRefusesBadArguments) {
  ASSERT_TRUE(test::haveCommand("cc"));
  const CDriver drv(ParamSet{}, test::scratchDir());
  ASSERT_TRUE(drv.ok()) << drv.log();
  // grid: a negative, NaN duration or a zero Ts give no grid; D = 0 a single point. init:
  // lookahead without a profile or with h = 0 is refused; profile: no points, a negative h.
  EXPECT_EQ(drv.run("govbad\n"), "0 0 0 1 -1 -1 -1 -1\n");
}

}  // namespace
}  // namespace fivebar
