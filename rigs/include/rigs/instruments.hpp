#pragma once
/// The lab instruments, reusable across rigs. Each reads what the physical instrument reads
/// (a camera frame, an angle sensor, a ruler, a proving ring), with that instrument's own
/// limitations (frame rate, pixel size, threshold, sampling), so that its error against the
/// engine's exact value ("truth") can be measured.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dem/types.hpp"
#include "media/image.hpp"
#include "render/camera.hpp"

namespace dem::rigs {

// ------------------------------------------------------------------------------ camera tracker

/// Which point of a silhouette the camera tracker follows.
enum class ReferencePoint {
  Lowest,    ///< lowest silhouette pixel (the drop tower's default: the seed's underside)
  Centroid,  ///< pixel centroid of the silhouette
  Top        ///< highest silhouette pixel
};

/// Parses "lowest", "centroid", "top".
std::optional<ReferencePoint> parseReferencePoint(const std::string& s);

/// One tracked frame.
struct TrackPoint {
  double time = 0.0;           ///< frame time (unit: s)
  Eigen::Vector2d pixel;       ///< reference point in the image (unit: px)
  Vec3 world;                  ///< reference point back-projected onto the camera's target plane (unit: m)
  int pixels = 0;              ///< silhouette area (unit: px)
};

/// Follows one object in rendered frames: segments the pixels whose colour is within
/// `tolerance` of the key colour (the object is rendered flat in that colour), takes the chosen
/// reference point, and back-projects it onto the plane through the camera target that faces
/// the camera. Under a perspective camera an object off that plane is read with the
/// perspective error a real camera has.
class CameraTracker {
 public:
  CameraTracker(const render::Camera& camera, media::Rgba8 key, int tolerance = 40,
                ReferencePoint ref = ReferencePoint::Lowest);
  /// Locates the object in one frame; nullopt if no pixel matches (object out of view).
  std::optional<TrackPoint> locate(const media::Image& frame, double time) const;
  /// Tracks and appends to the track; returns the point.
  std::optional<TrackPoint> record(const media::Image& frame, double time);
  const std::vector<TrackPoint>& track() const { return mTrack; }
  const render::Camera& camera() const { return mCamera; }

 private:
  render::Camera mCamera;
  media::Rgba8 mKey;
  int mTolerance;
  ReferencePoint mRef;
  std::vector<TrackPoint> mTrack;
};

// ------------------------------------------------------------------------------ inclinometer

/// An inclinometer on the tilting box: reads the tilt angle quantised to its resolution.
struct Inclinometer {
  double resolutionDeg = 0.1;  ///< (unit: deg)
  /// Reading of a true angle (unit: deg).
  double read(double trueAngleDeg) const;
};

/// Slip detector of the box camera, which looks down the box's normal at its floor: a seed has
/// slipped once its image has moved more than `threshold` relative to the box since the start.
/// The image is the seed's centre projected onto the floor's plane (x, y of the box frame; the
/// stand-in for its silhouette's centroid), in whole pixels of the camera; a movement along the
/// line of sight (z) is not seen.
class SlipDetector {
 public:
  SlipDetector(double threshold, double pixelSize);
  /// Sets the start positions (box frame, unit: m).
  void reset(const std::vector<Vec3>& startInBoxFrame);
  /// Feeds the current positions (box frame); returns the index of the first seed seen to
  /// slip, or -1. Once a slip is seen, it stays latched.
  int update(const std::vector<Vec3>& nowInBoxFrame);
  int slipped() const { return mSlipped; }
  double threshold() const { return mThreshold; }

 private:
  double mThreshold, mPixel;
  std::vector<Vec3> mStart;
  int mSlipped = -1;
};

// ------------------------------------------------------------------------------ ruler

/// Rest detector + ruler: the object is at rest once its speed has stayed below `speedLimit`
/// for `holdTime`; the ruler then reads the distance, rounded to its resolution.
class RestDetector {
 public:
  RestDetector(double speedLimit, double holdTime);
  /// Feeds the speed at time t (unit: m/s, s); returns true once at rest (latched).
  bool update(double time, double speed);
  bool atRest() const { return mAtRest; }
  double restTime() const { return mRestTime; }

 private:
  double mSpeedLimit, mHoldTime;
  double mBelowSince = -1.0, mRestTime = -1.0;
  bool mAtRest = false;
};

struct Ruler {
  double resolution = 0.5e-3;  ///< (unit: m) — a steel rule read to half a millimetre
  double read(double trueDistance) const;
};

// ------------------------------------------------------------------------------ load cell

/// A load cell (the proving ring of the shear box): samples a force at a fixed rate and
/// smooths it with a first-order low-pass of the given time constant, as a real cell's
/// bandwidth does.
class LoadCell {
 public:
  LoadCell(double sampleRate, double timeConstant);
  /// Feeds the instantaneous force at time t; returns true when a new sample was taken.
  bool update(double time, double force);
  /// Samples taken so far: (time s, filtered force N).
  const std::vector<std::pair<double, double>>& samples() const { return mSamples; }
  double last() const { return mFiltered; }

 private:
  double mPeriod, mTau;
  double mNext = 0.0, mFiltered = 0.0, mLastTime = -1.0;
  bool mPrimed = false;
  std::vector<std::pair<double, double>> mSamples;
};

// ------------------------------------------------------------------------------ heap profiler

/// The heap's upper boundary in a front photograph and the fitted angle of repose.
struct HeapProfile {
  std::vector<Eigen::Vector2d> boundary;  ///< (x, height) in metres, one per image column with material
  double angleDeg = std::nan("");          ///< fitted slope angle (unit: deg)
  double slope = 0.0, intercept = 0.0;     ///< height = slope * x + intercept over the fitted part (unit: m)
  double fitFrom = 0.0, fitTo = 0.0;       ///< x range of the fit (unit: m)
  double r2 = 0.0;                         ///< coefficient of determination of the fit
  int points = 0;                          ///< boundary points used in the fit
};

/// Settings of the angle-of-repose fit.
struct HeapFitSettings {
  double lowFraction = 0.2;   ///< fit only boundary points between these fractions of the heap height
  double highFraction = 0.8;
  bool rightFlank = true;     ///< the flank that falls towards +x (the heap flows out towards +x)
  /// Height the fractions are measured from (unit: m); NaN = the lowest boundary point.
  /// The image and particle profiles pass their floor height, so both fit the same band of
  /// heights whatever their lowest sampled point is.
  double baseHeight = std::numeric_limits<double>::quiet_NaN();
};

/// Fits a line to the slope part of a boundary (x, height) and returns the angle (deg).
HeapProfile fitRepose(std::vector<Eigen::Vector2d> boundary, const HeapFitSettings& s);

/// Extracts the upper boundary of the material from a photograph taken by an orthographic
/// front camera: per column, the topmost pixel that is not background (a colour farther than
/// `tolerance` from `background`), above `floorHeight`, converted to metres with the camera
/// model; then fits the repose line.
HeapProfile profileFromImage(const media::Image& photo, const render::Camera& camera, media::Rgba8 background,
                             int tolerance, double floorHeight, const HeapFitSettings& s);

/// The same fit on particle positions: per x bin of width `bin`, the highest sphere top.
HeapProfile profileFromParticles(const std::vector<Vec3>& centres, const std::vector<double>& radii, double bin,
                                 double floorHeight, const HeapFitSettings& s);

}  // namespace dem::rigs
