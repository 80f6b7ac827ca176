#include "rigs/progress.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace dem::rigs {

namespace {
std::string humanTime(double s) {
  if (s < 0 || s != s) return "?";
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{:.0f}m{:02.0f}s", std::floor(s / 60), std::fmod(s, 60.0));
  return fmt::format("{:.0f}h{:02.0f}m", std::floor(s / 3600), std::fmod(s / 60, 60.0));
}
}  // namespace

Progress::Progress(std::FILE* out, bool terminal) : mOut(out), mTerminal(terminal) {}

Progress Progress::silent() { return Progress(nullptr, false); }

void Progress::start(std::string label, double totalSimTime) {
  mLabel = std::move(label);
  mTotal = totalSimTime;
  mSimTime = 0.0;
  mStepsAtStart = mSteps;
  mStarted = true;
  mStart = mLastPrint = std::chrono::steady_clock::now();
  if (mOut && !mTerminal) std::fprintf(mOut, "[%s] started (%.3g s simulated)\n", mLabel.c_str(), mTotal);
}

void Progress::update(double simTime, std::int64_t steps) {
  mSimTime = simTime;
  mSteps = steps;
  if (!mOut || !mStarted) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - mLastPrint).count();
  if (since >= (mTerminal ? 0.2 : 10.0)) print(false);
}

void Progress::print(bool) {
  auto now = std::chrono::steady_clock::now();
  mLastPrint = now;
  double wall = std::chrono::duration<double>(now - mStart).count();
  double frac = mTotal > 0 ? std::min(1.0, mSimTime / mTotal) : 0.0;
  double rate = wall > 0 ? static_cast<double>(mSteps - mStepsAtStart) / wall : 0.0;
  double eta = frac > 0 ? wall * (1.0 - frac) / frac : -1.0;
  auto line = fmt::format("[{}] {:5.1f}%  t = {:.4g}/{:.4g} s  {:.3g} steps/s  ETA {}", mLabel, 100.0 * frac,
                          mSimTime, mTotal, rate, humanTime(eta));
  if (mTerminal)
    std::fprintf(mOut, "\r\033[K%s", line.c_str());
  else
    std::fprintf(mOut, "%s\n", line.c_str());
  std::fflush(mOut);
}

void Progress::finish(const std::string& message) {
  if (!mOut || !mStarted) return;
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
  auto line = fmt::format("[{}] done in {:.1f} s{}{}", mLabel, wall, message.empty() ? "" : ": ", message);
  if (mTerminal) std::fprintf(mOut, "\r\033[K");
  std::fprintf(mOut, "%s\n", line.c_str());
  std::fflush(mOut);
  mStarted = false;
}

void Progress::note(const std::string& line) {
  if (!mOut) return;
  if (mTerminal) std::fprintf(mOut, "\r\033[K");
  std::fprintf(mOut, "%s\n", line.c_str());
  std::fflush(mOut);
}

}  // namespace dem::rigs
