// Instruments. They see only what their physical counterpart sees: pixels, a quantised angle,
// a ruler reading, a filtered force. Rationale for each approximation is at its function.
#include "rigs/instruments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace dem::rigs {

std::optional<ReferencePoint> parseReferencePoint(const std::string& s) {
  if (s == "lowest") return ReferencePoint::Lowest;
  if (s == "centroid") return ReferencePoint::Centroid;
  if (s == "top") return ReferencePoint::Top;
  return std::nullopt;
}

namespace {
bool near(media::Rgba8 a, media::Rgba8 b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}
}  // namespace

CameraTracker::CameraTracker(const render::Camera& camera, media::Rgba8 key, int tolerance, ReferencePoint ref)
    : mCamera(camera), mKey(key), mTolerance(tolerance), mRef(ref) {}

std::optional<TrackPoint> CameraTracker::locate(const media::Image& frame, double time) const {
  int count = 0, minY = frame.height, maxY = -1;
  double sumX = 0.0, sumY = 0.0;
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) {
      if (!near(frame.at(x, y), mKey, mTolerance)) continue;
      ++count;
      sumX += x + 0.5;
      sumY += y + 0.5;
      minY = std::min(minY, y);
      maxY = std::max(maxY, y);
    }
  }
  if (count == 0) return std::nullopt;
  Eigen::Vector2d px;
  if (mRef == ReferencePoint::Centroid) {
    px = {sumX / count, sumY / count};
  } else {
    // The silhouette's extreme row; its outer pixel edge is the object's edge to within a pixel.
    int row = mRef == ReferencePoint::Lowest ? maxY : minY;
    double rowX = 0.0;
    int n = 0;
    for (int x = 0; x < frame.width; ++x)
      if (near(frame.at(x, row), mKey, mTolerance)) {
        rowX += x + 0.5;
        ++n;
      }
    px = {rowX / n, mRef == ReferencePoint::Lowest ? row + 1.0 : static_cast<double>(row)};
  }
  const double depth = (mCamera.target - mCamera.position).dot(mCamera.forward());
  return TrackPoint{time, px, mCamera.unproject(px, depth), count};
}

std::optional<TrackPoint> CameraTracker::record(const media::Image& frame, double time) {
  auto p = locate(frame, time);
  if (p) mTrack.push_back(*p);
  return p;
}

double Inclinometer::read(double trueAngleDeg) const {
  if (resolutionDeg <= 0) return trueAngleDeg;
  return std::round(trueAngleDeg / resolutionDeg) * resolutionDeg;
}

SlipDetector::SlipDetector(double threshold, double pixelSize) : mThreshold(threshold), mPixel(pixelSize) {}

void SlipDetector::reset(const std::vector<Vec3>& start) {
  mStart = start;
  mSlipped = -1;
}

int SlipDetector::update(const std::vector<Vec3>& now) {
  if (mSlipped >= 0) return mSlipped;
  // The camera looks down the box's normal (z of the box frame) at its floor: it sees a seed's
  // position in the floor's plane, in whole pixels; a movement along its line of sight (a seed
  // lifting or settling) is not seen.
  auto image = [&](const Vec3& v) {
    const Eigen::Vector2d xy(v.x(), v.y());
    if (mPixel <= 0) return xy;
    return Eigen::Vector2d((xy.array() / mPixel).round() * mPixel);
  };
  for (std::size_t i = 0; i < now.size() && i < mStart.size(); ++i) {
    if ((image(now[i]) - image(mStart[i])).norm() > mThreshold) {
      mSlipped = static_cast<int>(i);
      break;
    }
  }
  return mSlipped;
}

RestDetector::RestDetector(double speedLimit, double holdTime) : mSpeedLimit(speedLimit), mHoldTime(holdTime) {}

bool RestDetector::update(double time, double speed) {
  if (mAtRest) return true;
  if (speed < mSpeedLimit) {
    if (mBelowSince < 0) mBelowSince = time;
    if (time - mBelowSince >= mHoldTime) {
      mAtRest = true;
      mRestTime = time;
    }
  } else {
    mBelowSince = -1.0;
  }
  return mAtRest;
}

double Ruler::read(double d) const { return resolution > 0 ? std::round(d / resolution) * resolution : d; }

LoadCell::LoadCell(double sampleRate, double timeConstant) : mPeriod(1.0 / sampleRate), mTau(timeConstant) {}

bool LoadCell::update(double time, double force) {
  if (!mPrimed) {
    mFiltered = force;
    mPrimed = true;
  } else if (mTau > 0) {
    double alpha = 1.0 - std::exp(-(time - mLastTime) / mTau);
    mFiltered += alpha * (force - mFiltered);
  } else {
    mFiltered = force;
  }
  mLastTime = time;
  if (time + 1e-12 < mNext) return false;
  mSamples.emplace_back(time, mFiltered);
  mNext += mPeriod;
  if (mNext < time) mNext = time + mPeriod;
  return true;
}

HeapProfile fitRepose(std::vector<Eigen::Vector2d> boundary, const HeapFitSettings& s) {
  HeapProfile h;
  std::sort(boundary.begin(), boundary.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
  h.boundary = boundary;
  if (boundary.size() < 3) return h;
  auto peak = std::max_element(boundary.begin(), boundary.end(), [](const auto& a, const auto& b) { return a.y() < b.y(); });
  const double top = peak->y();
  const double base = std::isnan(s.baseHeight)
                          ? std::min_element(boundary.begin(), boundary.end(),
                                             [](const auto& a, const auto& b) { return a.y() < b.y(); })->y()
                          : s.baseHeight;
  const double lo = base + s.lowFraction * (top - base), hi = base + s.highFraction * (top - base);
  std::vector<Eigen::Vector2d> pts;
  for (auto it = boundary.begin(); it != boundary.end(); ++it) {
    bool onFlank = s.rightFlank ? it->x() >= peak->x() : it->x() <= peak->x();
    if (onFlank && it->y() >= lo && it->y() <= hi) pts.push_back(*it);
  }
  h.points = static_cast<int>(pts.size());
  if (pts.size() < 2) return h;
  double mx = 0, my = 0;
  for (const auto& p : pts) {
    mx += p.x();
    my += p.y();
  }
  mx /= static_cast<double>(pts.size());
  my /= static_cast<double>(pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : pts) {
    sxx += (p.x() - mx) * (p.x() - mx);
    sxy += (p.x() - mx) * (p.y() - my);
    syy += (p.y() - my) * (p.y() - my);
  }
  if (sxx <= 0) return h;
  h.slope = sxy / sxx;
  h.intercept = my - h.slope * mx;
  h.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
  h.angleDeg = std::atan(std::abs(h.slope)) * 180.0 / M_PI;
  h.fitFrom = pts.front().x();
  h.fitTo = pts.back().x();
  return h;
}

HeapProfile profileFromImage(const media::Image& photo, const render::Camera& camera, media::Rgba8 background,
                             int tolerance, double floorHeight, const HeapFitSettings& s) {
  std::vector<Eigen::Vector2d> boundary;
  const double depth = (camera.target - camera.position).dot(camera.forward());
  for (int x = 0; x < photo.width; ++x) {
    for (int y = 0; y < photo.height; ++y) {
      if (near(photo.at(x, y), background, tolerance)) continue;
      Vec3 w = camera.unproject(Eigen::Vector2d(x + 0.5, static_cast<double>(y)), depth);
      if (w.z() > floorHeight) boundary.emplace_back(w.x(), w.z());
      break;
    }
  }
  HeapFitSettings fs = s;
  if (std::isnan(fs.baseHeight)) fs.baseHeight = floorHeight;
  return fitRepose(std::move(boundary), fs);
}

HeapProfile profileFromParticles(const std::vector<Vec3>& centres, const std::vector<double>& radii, double bin,
                                 double floorHeight, const HeapFitSettings& s) {
  if (centres.empty()) return {};
  double xmin = centres[0].x(), xmax = xmin;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    xmin = std::min(xmin, centres[i].x() - radii[i]);
    xmax = std::max(xmax, centres[i].x() + radii[i]);
  }
  auto nb = static_cast<std::size_t>(std::ceil((xmax - xmin) / bin)) + 1;
  std::vector<double> top(nb, -1e300);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    // A sphere covers the bins its silhouette spans; its top there is the circle's height.
    auto b0 = static_cast<std::size_t>(std::max(0.0, std::floor((centres[i].x() - radii[i] - xmin) / bin)));
    auto b1 = std::min(nb - 1, static_cast<std::size_t>(std::floor((centres[i].x() + radii[i] - xmin) / bin)));
    for (std::size_t b = b0; b <= b1; ++b) {
      double xc = xmin + (static_cast<double>(b) + 0.5) * bin;
      double dx = xc - centres[i].x();
      if (std::abs(dx) > radii[i]) continue;
      top[b] = std::max(top[b], centres[i].z() + std::sqrt(radii[i] * radii[i] - dx * dx));
    }
  }
  std::vector<Eigen::Vector2d> boundary;
  for (std::size_t b = 0; b < nb; ++b)
    if (top[b] > floorHeight) boundary.emplace_back(xmin + (static_cast<double>(b) + 0.5) * bin, top[b]);
  HeapFitSettings fs = s;
  if (std::isnan(fs.baseHeight)) fs.baseHeight = floorHeight;
  return fitRepose(std::move(boundary), fs);
}

}  // namespace dem::rigs
