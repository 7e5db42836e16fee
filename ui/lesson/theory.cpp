#include "ui/lesson/theory.h"

#include <QMap>
#include <QTextBrowser>
#include <QVBoxLayout>

#include "ui/plots/plot_panel.h"

namespace fivebar::ui {
namespace {

// One explanation: what, equation, reading, one thing to try. Equation numbers are the paper's
// (Wobbe, Nguyen, Schumacher); what the studio computes is named where it differs from the paper.
QString section(const QString& what, const QString& equation, const QString& read,
                const QString& trying) {
  return QStringLiteral(
             "<h3>What it shows</h3><p>%1</p><h3>Equation</h3><p>%2</p>"
             "<h3>How to read it</h3><p>%3</p><h3>Try this</h3><p>%4</p>")
      .arg(what, equation, read, trying);
}

const QMap<QString, TheoryText>& table() {
  static const QMap<QString, TheoryText> t{
      {"workspace",
       {QObject::tr("Workspace and paths (Fig. 8, 9)"),
        section(QObject::tr(
                    "The FIVEBAR seen from above, to scale (1 m = 1 m on both axes): the motors "
                    "A<sub>1</sub>, A<sub>2</sub>, the cranks and rods of the focus mode, the "
                    "region where the end effector E may go (reachable and clear of both "
                    "singularities), the reference path (dashed) and the path of every mode "
                    "compared, as in Fig. 9."),
                QObject::tr("The kinematics ẋ = J q̇, τ = J<sup>T</sup> f (eq. 1, 2) map the "
                            "motors to E; the controller works on x in Cartesian space after the "
                            "inverse-dynamics feedback of eq. (9), which turns the robot into two "
                            "decoupled double integrators (with the inverter delay, eq. 10)."),
                QObject::tr(
                    "A path that leaves the dashed reference is a <i>distortion</i> (eq. 23, "
                    "the Distortion plot). Where an axis saturates, the saturated cascade (red) "
                    "leaves the line; AWCA (blue) keeps to it and only arrives later. "
                    "<i>View</i> switches between the mechanism, the path detail (Fig. 9) and "
                    "the whole workspace (Fig. 8)."),
                QObject::tr(
                    "Hover a time plot: the mechanism is drawn where the focus mode was at that "
                    "time. Then raise the speed factor (Scenario) and watch which path leaves "
                    "the line first."))}},
      {"actuation",
       {QObject::tr("Actuating variables u, v (Fig. 11)"),
        section(QObject::tr(
                    "Per axis, the output of the saturation v = sat(u) of every mode (solid), the "
                    "controller's demand u into the saturation (dotted; by default only of the "
                    "focus mode) and the bounds ±u<sub>max</sub> (dashed)."),
                QObject::tr(
                    "v = sat(u) with the bound u<sub>max</sub> per axis (eq. 13b, 15); the "
                    "difference δ = v − u drives the windup (eq. 13a: y = y<sub>l</sub> + "
                    "H<sub>δ</sub> δ). With the torque bound, u<sub>max</sub> follows the state "
                    "(eq. 24), so the dashed bounds move."),
                QObject::tr(
                    "Where the dotted u leaves the band ±u<sub>max</sub>, the axis saturates and "
                    "δ ≠ 0. Without anti-windup, u keeps growing while v is stuck at the bound "
                    "(the integrator of K<sub>vel</sub>, eq. 11, winds up) and comes back late: "
                    "the overshoot. With AWCS/AWCA, u stays close to the bound: δ is cut down, "
                    "as the paper says of Fig. 11."),
                QObject::tr(
                    "Choose <i>u and v of all modes</i> in the header and compare how far u goes "
                    "beyond the bound for the saturated cascade and for AWCA."))}},
      {"distortion",
       {QObject::tr("Distortion d(t), eq. (23) (Fig. 12)"),
        section(
            QObject::tr("d(t) of every mode, in mm: how far E is from the reference <i>path</i>."),
            QObject::tr(
                "d(t) = dist(x<sub>act</sub>(t), x<sub>traj</sub>) (eq. 23): the distance "
                "from the actual position to the <i>set of points</i> of the current part's "
                "reference path x<sub>traj</sub>, not to the reference point at time t. d_max "
                "is its largest value (section V); the lateral d_max of the Comparison is the "
                "distance to the extrapolated path x*<sub>traj</sub>."),
            QObject::tr(
                "Lagging behind along the path costs no d: a mode that follows the line late "
                "has d ≈ 0. Leaving the line sideways, or running past the end point of a "
                "part (an overshoot along the path, which leaves the segment's set of "
                "points), raises d. That is why AWCA's d_max can exceed AWCS's while its "
                "lateral d_max is far smaller."),
            QObject::tr(
                "Compare d_max and lateral d_max of AWCS and AWCA in the Metrics table; then "
                "lower D (Controller) and watch the bumps of d grow."))}},
      {"positions",
       {QObject::tr("Positions x(t), y(t) (Fig. 10)"),
        section(
            QObject::tr("The coordinates x(t) (top) and y(t) (bottom) of E for every mode, against "
                        "the reference x<sub>ref</sub>(t) (black)."),
            QObject::tr("The cascade of eq. (11) with the parameters of eq. (12) makes the linear "
                        "loop follow x<sub>ref</sub>; under saturation y = y<sub>l</sub> + "
                        "H<sub>δ</sub> δ (eq. 13a): the tracking error is the windup's "
                        "H<sub>δ</sub> δ, bounded by ‖H<sub>δ</sub>‖<sub>1</sub> ‖δ‖<sub>∞</sub> "
                        "(eq. 17, 21)."),
            QObject::tr(
                "The gap between a curve and the reference is the tracking error in time. "
                "A saturated axis lags; the cascade without anti-windup then overshoots the "
                "end value; AWCA makes the other axis lag as well, in proportion "
                "(eq. 18), which keeps E on the path. The cycle time is when the last "
                "curve settles."),
            QObject::tr("Hover the end of the second part: the cursor gives every mode's value and "
                        "the workspace draws the mechanism at that instant."))}},
      {"velocity_locus",
       {QObject::tr("Velocity-error locus (Fig. 13)"),
        section(
            QObject::tr("The velocity error ẋ<sub>ref</sub> − ẋ of every mode as a point moving "
                        "in the plane during one part of the trajectory (part 2, the overloaded "
                        "diagonal, by default), and the direction of that part's path (dashed). "
                        "The studio draws it in m/s; the paper's Fig. 13 is normalized to the "
                        "largest error of the saturated case (b)."),
            QObject::tr(
                "AWCA couples the axes by γ<sub>(i,j)</sub> = ẋ<sub>i,ref</sub> / "
                "ẋ<sub>j,ref</sub> (eq. 18) through P<sub>k</sub>, H<sub>δ,k</sub>, "
                "L<sub>v,k</sub> (eq. 19); the eigenvalues of L<sub>v,k</sub> stay those of "
                "eq. (14) (eq. 20), the error is bounded by √(1 + γ²) T<sub>1</sub> "
                "‖δ‖<sub>∞</sub> (eq. 21) and, stationary, points along "
                "ẋ<sub>ref</sub>/|ẋ<sub>ref</sub>| (eq. 22)."),
            QObject::tr("An error along the dashed line only delays E on its path; an error across "
                        "it bends the path. AWCA's locus lies on the line (eq. 22), AWCS's and the "
                        "saturated cascade's leave it: one axis saturates, the other does not "
                        "know. Hovering splits a point into its along- and across-path parts."),
            QObject::tr("Set γ at rest or the axis k (Anti-windup) and see whether AWCA's locus "
                        "still keeps to the line."))}},
      {"nyquist",
       {QObject::tr("Nyquist plot / harmonic balance (Fig. 6, eq. 15, 16)"),
        section(QObject::tr(
                    "−L<sub>v</sub>(jω), the loop around the saturation, of every mode (solid: "
                    "velocity loop only, as in Fig. 6; dotted: the position loop closed too), the "
                    "locus −1/N(û) of the saturation's describing function with ticks at û/"
                    "u<sub>max</sub>, their intersections and, per mode, a ◆ where the run got."),
                QObject::tr(
                    "N(û) = (2/π)[arcsin(u<sub>max</sub>/û) + (u<sub>max</sub>/û)√(1 − "
                    "(u<sub>max</sub>/û)²)] for û &gt; u<sub>max</sub>, 1 below (eq. 15); a limit "
                    "cycle of amplitude û and frequency ω needs −L<sub>v</sub>(jω) N(û) + 1 = 0 "
                    "(eq. 16), i.e. −L<sub>v</sub>(jω) = −1/N(û). For the anti-windup design "
                    "L<sub>v</sub> = −((T<sub>2</sub> − T<sub>1</sub>)s + 1)/(T<sub>1</sub>s) "
                    "(eq. 14): −L<sub>v</sub>(jω) is the vertical line Re = (T<sub>2</sub> − "
                    "T<sub>1</sub>)/T<sub>1</sub> &gt; −1."),
                QObject::tr(
                    "−1/N runs from −1 (û = u<sub>max</sub>) to −∞ along the negative real axis. "
                    "No crossing: no limit cycle, the verdict below the plot says so. A crossing "
                    "predicts one: ● stable (a sustained oscillation), ○ unstable (by Loeb's "
                    "criterion): its û is the edge of the region of attraction, a run whose ◆ "
                    "gets beyond it diverges. Harmonic balance is an approximation: it speaks of "
                    "oscillations, not of how far a run overshoots."),
                QObject::tr(
                    "Compare the saturated cascade's full view (dotted) with its velocity view, "
                    "then raise the speed factor until the saturated run's ◆ passes the "
                    "unstable crossing."))}},
      {"comparison",
       {QObject::tr("Comparison of the modes (Fig. 14)"),
        section(
            QObject::tr(
                "For each benchmark of section V (d_max, the distortion area Δ<sub>A</sub>, "
                "lateral d_max, |Δẋ|<sub>max</sub>, |δ|<sub>max</sub>, the cycle time, the "
                "time in saturation, the end-point overshoot) one bar per mode."),
            QObject::tr(
                "<b>Normalization:</b> every bar is the mode's value <i>divided by the value "
                "of the reference mode</i> chosen in <i>Normalize to</i>, by default the "
                "saturated cascade (b), as in the paper's Fig. 14; the dashed line is 1. If "
                "the reference diverged, the bars are divided by AWCS's values (or the first "
                "finished mode's) and the caption says so. d_max = max d(t) (eq. 23), "
                "Δ<sub>A</sub> the area between the path and x*<sub>traj</sub>."),
            QObject::tr("Below 1: better than the saturated cascade. Compare AWCS and AWCA: their "
                        "|Δẋ|<sub>max</sub> stay large (the axes are slowed down), but the "
                        "distortion is small: tracking is traded for a longer cycle time. Bars "
                        "beyond 3 are clipped and labelled in red; the Metrics dock gives the "
                        "absolute values."),
            QObject::tr("Normalize to <i>linear</i> instead: how much worse than the unsaturated "
                        "loop is each mode?"))}},
      {"sweep",
       {QObject::tr("Sweep"),
        section(QObject::tr(
                    "One metric of one mode over a grid of one parameter (a line) or two (a heat "
                    "map), each point a whole run of the scenario."),
                QObject::tr(
                    "Each point is the run of the engine at that set; the outline marks where "
                    "harmonic balance predicts a limit cycle (eq. 16), hatched points diverged. "
                    "T<sub>1</sub> is a flat direction of every path metric: by eq. (14) it "
                    "scales only the effect of δ, ‖H<sub>δ</sub>‖<sub>1</sub> = T<sub>1</sub> "
                    "(eq. 17), not the path."),
                QObject::tr(
                    "Colour (or height) is the metric in its unit; ✛ is the current set. Hover a "
                    "point for all its metrics and its verdict; click it to apply it (one undo "
                    "step)."),
                QObject::tr(
                    "Sweep T<sub>2</sub> against u<sub>max,x</sub> on the <i>severe</i> preset "
                    "for AWCA's cycle time, then sweep T<sub>1</sub> alone and read the label."))}},
  };
  return t;
}

}  // namespace

TheoryText theoryFor(const QString& plotId) {
  return table().value(plotId);
}

TheoryPopup::TheoryPopup(PlotPanel* plot) : QDialog(plot) {
  setObjectName("theory_popup");
  const TheoryText t = theoryFor(plot->id());
  setWindowTitle(tr("About this plot: %1").arg(t.title.isEmpty() ? plot->title() : t.title));
  setModal(false);
  auto* box = new QVBoxLayout(this);
  box->setContentsMargins(6, 6, 6, 6);
  browser_ = new QTextBrowser(this);
  browser_->setOpenExternalLinks(false);
  browser_->setHtml(QStringLiteral("<h2>%1</h2>").arg(t.title.isEmpty() ? plot->title() : t.title) +
                    (t.html.isEmpty() ? tr("<p>No explanation for this plot.</p>") : t.html));
  box->addWidget(browser_);
  resize(520, 560);
}

TheoryPopup* showTheory(PlotPanel* plot) {
  auto* popup =
      plot->findChild<TheoryPopup*>(QStringLiteral("theory_popup"), Qt::FindDirectChildrenOnly);
  if (!popup) popup = new TheoryPopup(plot);
  popup->show();
  popup->raise();
  popup->activateWindow();
  return popup;
}

}  // namespace fivebar::ui
