// The c export: the header compiles as strict C99, and its reference implementation matches the
// core's anti-windup block (makeVelocityLoop) and the controller's cascade sample by sample.
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/control/anti_windup.hpp"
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
const char* const kDriver = R"C(#include <stdio.h>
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

}  // namespace
}  // namespace fivebar
