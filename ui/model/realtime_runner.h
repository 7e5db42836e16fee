#pragma once
// Real-time runs: one Simulation per mode, stepped on a 60 Hz timer so that simulated time
// follows wall time at the chosen speed (0.1x, 0.5x, 1x, or as fast as possible). Each tick
// steps every lane up to the target time (at most a fixed compute budget, so the GUI stays
// responsive when the machine cannot keep up) and then emits frame() once: the plots redraw
// per frame, never per sample.

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>
#include <memory>
#include <string>
#include <vector>

#include "core/params/param_set.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar::ui {

class RealtimeRunner : public QObject {
  Q_OBJECT

 public:
  struct Lane {
    std::string mode;
    std::unique_ptr<Simulation> sim;  ///< null when it could not be built
    std::string error;
  };

  explicit RealtimeRunner(QObject* parent = nullptr);
  ~RealtimeRunner() override;

  /// Builds one simulation per mode at t = 0 (paused). Lanes that cannot start keep the error.
  void configure(const ParamSet& p, const std::vector<std::string>& modes);
  const std::vector<Lane>& lanes() const { return lanes_; }
  const ParamSet& params() const { return params_; }
  bool configured() const { return !lanes_.empty(); }

  /// Speed factor of simulated to wall time; 0 = as fast as possible.
  void setSpeed(double speed);
  double speed() const { return speed_; }
  void play();
  void pause();
  void togglePlay() { playing() ? pause() : play(); }
  /// One controller sample of every lane (paused).
  void stepOnce();
  /// Back to t = 0 with the same parameters (paused).
  void reset();
  bool playing() const { return timer_.isActive(); }
  bool finished() const;
  /// Simulated time of the furthest lane (s).
  double simTime() const;
  double endTime() const;
  /// The one clock the studio shows (status message, time label, end of run): simTime() never
  /// past endTime() (the last lane's step counter may stand one sample beyond the end).
  double clock() const;
  /// Measured simulated/wall time over the last second of playing.
  double realTimeFactor() const { return rtf_; }
  /// Frames per second of the last second.
  double frameRate() const { return fps_; }

  /// Compute budget per frame (ms) of the as-fast-as-possible speed and of catching up.
  static constexpr int kFrameBudgetMs = 12;
  static constexpr int kFrameIntervalMs = 16;

 signals:
  void frame();
  /// New lanes (configure() or reset()): whoever draws them starts over.
  void lanesReset();
  void stateChanged();
  void runFinished();

 private:
  void tick();
  void advanceTo(double t, const QElapsedTimer& budget);

  ParamSet params_;
  std::vector<std::string> modes_;
  std::vector<Lane> lanes_;
  QTimer timer_;
  QElapsedTimer wall_;
  double speed_ = 1.0;
  double target_ = 0;  // simulated time the lanes should have reached
  double rtf_ = 0, fps_ = 0;
  // RTF / fps window
  QElapsedTimer window_;
  double windowSim0_ = 0;
  int windowFrames_ = 0;
};

}  // namespace fivebar::ui
