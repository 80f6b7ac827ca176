#pragma once
/// Progress reporting for long runs: a live `\r` line on a terminal (percent, simulated time,
/// steps/s, ETA), plain periodic lines otherwise (logs, CI).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace dem::rigs {

/// Reports the progress of one task. Cheap to call every step: it prints at most every
/// `interval` (terminal: 0.2 s; plain: 10 s).
class Progress {
 public:
  /// `out` = stream to print to; `terminal` = live line (usually isatty(fileno(out))).
  Progress(std::FILE* out, bool terminal);
  /// A silent reporter (tests, library use).
  static Progress silent();

  /// Starts a task with a label and its total amount of simulated time (unit: s).
  void start(std::string label, double totalSimTime);
  /// Updates with the simulated time reached and the total number of steps so far.
  void update(double simTime, std::int64_t steps);
  /// Ends the task with a closing message ("done in 3.2 s").
  void finish(const std::string& message = {});
  /// Prints a line of its own (clears the live line first).
  void note(const std::string& line);

  bool enabled() const { return mOut != nullptr; }

 private:
  void print(bool force);
  std::FILE* mOut = nullptr;
  bool mTerminal = false;
  std::string mLabel;
  double mTotal = 0.0, mSimTime = 0.0;
  std::int64_t mSteps = 0, mStepsAtStart = 0;
  bool mStarted = false;
  std::chrono::steady_clock::time_point mStart, mLastPrint;
};

}  // namespace dem::rigs
