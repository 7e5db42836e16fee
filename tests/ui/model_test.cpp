// The UI's model layer: the field table, the workspace boundary, the document.
#include <gtest/gtest.h>
#include <QUndoStack>

#include "core/common/error.hpp"
#include "core/model/fivebar.hpp"
#include "core/model/workspace_boundary.hpp"
#include "core/params/param_json.hpp"
#include "ui/model/param_fields.h"
#include "ui/model/studio_document.h"
#include "ui/studio_app.h"

namespace fivebar::ui::test {
namespace {

TEST(ParamFields, EveryFieldReadsWhatItWrites) {
  for (const ParamField& f : paramFields()) {
    ParamSet p;
    if (f.kind == FieldKind::Number) {
      const double v = (f.sliderMin + 0.37 * (f.sliderMax - f.sliderMin)) / f.scale;
      f.set(p, v);
      EXPECT_DOUBLE_EQ(f.get(p), v) << f.key.toStdString();
      EXPECT_LE(f.spinMin, f.sliderMin) << f.key.toStdString();
      EXPECT_GE(f.spinMax, f.sliderMax) << f.key.toStdString();
      if (f.logScale) {
        EXPECT_GT(f.sliderMin, 0) << f.key.toStdString();
      }
    } else if (f.kind == FieldKind::Choice) {
      for (const QString& c : f.choices) {
        f.setChoice(p, c);
        EXPECT_EQ(f.getChoice(p), c) << f.key.toStdString();
      }
    } else {
      f.setFlag(p, true);
      EXPECT_TRUE(f.getFlag(p));
      f.setFlag(p, false);
      EXPECT_FALSE(f.getFlag(p));
    }
    EXPECT_FALSE(f.tooltip.isEmpty()) << f.key.toStdString();
    EXPECT_TRUE(paramGroups().contains(f.group)) << f.key.toStdString();
  }
  // The tooltips are the schema's: the path, the meaning, the equation of the paper, the bound.
  const QString d = findField("controller.D")->tooltip;
  EXPECT_TRUE(d.startsWith("controller.D: damping of the cascade")) << d.toStdString();
  EXPECT_TRUE(d.contains("(eq. (12))") && d.contains("in [0.05, 10]")) << d.toStdString();
  EXPECT_TRUE(findField("anti_windup.T2")->tooltip.contains("< anti_windup.T1"));
  // The domain of a number editor is the schema's bound (in display units: T1 in ms).
  EXPECT_DOUBLE_EQ(findField("anti_windup.T1")->spinMax, 10e3);
  EXPECT_DOUBLE_EQ(findField("controller.D")->spinMin, 0.05);
  EXPECT_TRUE(findField("anti_windup.T1")->tooltip.contains("eq. (14)"));
  EXPECT_TRUE(findField("saturation.mode")->tooltip.contains("eq. (24)"));
  // Time constants use logarithmic sliders.
  for (const char* k :
       {"controller.T_el", "controller.Ts", "anti_windup.T1", "anti_windup.T2", "anti_windup.T_t"})
    EXPECT_TRUE(findField(k)->logScale) << k;
}

TEST(ParamFields, DefaultsLieInTheSpinRanges) {
  const ParamSet p;
  for (const ParamField& f : paramFields())
    if (f.kind == FieldKind::Number) {
      const double v = f.get(p) * f.scale;
      EXPECT_GE(v, f.spinMin) << f.key.toStdString();
      EXPECT_LE(v, f.spinMax) << f.key.toStdString();
    }
}

TEST(ParamFields, ErrorsLandOnTheirEditor) {
  EXPECT_EQ(fieldForError("anti_windup.T2"), "anti_windup.T2");
  EXPECT_EQ(fieldForError("robot.tau_max[1]"), "robot.tau_max");
  EXPECT_EQ(fieldForError("saturation.u_max[1]"), "saturation.u_max[1]");
  EXPECT_EQ(fieldForError("scenario.segments[3].to"), "scenario.builtin");
  EXPECT_EQ(fieldForError("bullet.payload"), "plant.mismatch.payload");
  EXPECT_EQ(fieldForError("bullet.crank_mass_error"), "plant.mismatch.crank_mass_scale");
  EXPECT_EQ(fieldForError("bullet.solver_iterations"), "plant.type");
  EXPECT_TRUE(fieldForError("robot.crank[0]").isEmpty());
  // Validation errors of every field the panel edits name a field it has.
  ParamSet p;
  p.anti_windup.T2 = 1;
  try {
    validate(p);
    FAIL() << "T2 > T1 must be refused";
  } catch (const ParamError& e) {
    EXPECT_NE(findField(fieldForError(QString::fromStdString(e.field()))), nullptr);
    EXPECT_TRUE(friendlyError(QString::fromUtf8(e.what())).startsWith("T_2:"));
  }
}

TEST(WorkspaceBoundary, SeparatesValidFromInvalidPoses) {
  const RobotParams robot;
  const FiveBar fb(robot);
  const WorkspaceBoundary w = computeWorkspaceBoundary(robot, 121);
  ASSERT_FALSE(w.polylines.empty());
  // Every boundary point has valid and invalid poses within a cell of it.
  const double h = std::max(w.dx, w.dy);
  int checked = 0;
  for (const auto& line : w.polylines) {
    EXPECT_EQ(line.front(), line.back()) << "marching squares closes every loop";
    for (size_t i = 0; i < line.size(); i += 7) {
      bool in = false, out = false;
      for (double a = 0; a < 6.283; a += 0.39) {
        const Vec2 q = line[i] + 0.5 * h * Vec2(std::cos(a), std::sin(a));
        (fb.poseOk(q) ? in : out) = true;
      }
      EXPECT_TRUE(in && out) << "(" << line[i].x() << ", " << line[i].y() << ")";
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
  // The paper's trajectory lies inside.
  for (const Vec2& p : {Vec2(0.10, 0.25), Vec2(-0.15, 0.25), Vec2(0.15, 0.40)}) {
    EXPECT_TRUE(fb.poseOk(p));
    EXPECT_GE(p.x(), w.lo.x());
    EXPECT_LE(p.y(), w.hi.y());
  }
  // Cached per geometry.
  EXPECT_EQ(workspaceBoundary(robot).get(), workspaceBoundary(robot).get());
  RobotParams longer = robot;
  longer.rod = {0.40, 0.40};
  EXPECT_NE(workspaceBoundary(robot).get(), workspaceBoundary(longer).get());
}

TEST(StudioDocument, MergesOneDragAndKeepsTypedStepsApart) {
  StudioDocument doc;
  ParamSet p = doc.params();
  p.controller.D = 0.8;
  EXPECT_TRUE(doc.change(p, "a", "controller.D", 7));
  p.controller.D = 0.9;
  EXPECT_TRUE(doc.change(p, "b", "controller.D", 7));
  EXPECT_EQ(doc.undoStack()->count(), 1) << "same field and session merge";
  p.controller.D = 1.0;
  EXPECT_TRUE(doc.change(p, "c", "controller.D", 0));
  p.controller.D = 1.1;
  EXPECT_TRUE(doc.change(p, "d", "controller.D", 0));
  EXPECT_EQ(doc.undoStack()->count(), 3) << "session 0 never merges";
  EXPECT_FALSE(doc.change(p, "same", "controller.D", 0)) << "no step without a change";
  doc.undoStack()->undo();
  doc.undoStack()->undo();
  EXPECT_DOUBLE_EQ(doc.params().controller.D, 0.9);
  doc.undoStack()->undo();
  EXPECT_NEAR(doc.params().controller.D, ParamSet{}.controller.D, 0);
  EXPECT_FALSE(doc.modified());
}

TEST(StudioApp, ParsesSizes) {
  EXPECT_EQ(parseSize("1920x1080"), QSize(1920, 1080));
  EXPECT_EQ(parseSize(" 1280X800 "), QSize(1280, 800));
  EXPECT_FALSE(parseSize("1920").isValid());
  EXPECT_FALSE(parseSize("10x10").isValid());
  EXPECT_FALSE(parseSize("axb").isValid());
}

}  // namespace
}  // namespace fivebar::ui::test
