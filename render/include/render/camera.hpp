#pragma once
/// A pinhole (perspective) or orthographic camera with the lab camera's conventions.
///
/// Pixel coordinates: x to the right from the left edge, y downwards from the top edge, both in
/// pixels; pixel (i, j) covers [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5).
/// Depth: distance from the camera along its viewing direction (unit: m).
/// World frame: SI metres, z up (the rigs' convention), but any `up` may be given.
#include <expected>
#include <string>

#include <Eigen/Core>

#include "dem/types.hpp"

namespace dem::render {

/// How the camera projects.
enum class Projection {
  Perspective,   ///< pinhole: vertical field of view `fovY`
  Orthographic,  ///< parallel: fixed image scale `pixelsPerMetre`
};

/// A point projected into the image.
struct ProjectedPoint {
  Eigen::Vector2d pixel;  ///< image position (unit: px, see the file comment for conventions)
  double depth = 0.0;     ///< distance along the viewing direction (unit: m); <= 0 behind the camera
};

/// A ray through a pixel, in world coordinates.
struct Ray {
  Vec3 origin;     ///< (unit: m)
  Vec3 direction;  ///< unit vector
};

/// Camera model shared by the renderer, instruments that measure from images, and overlays.
struct Camera {
  Projection projection = Projection::Perspective;  ///< perspective or orthographic
  Vec3 position{0.0, -1.0, 0.0};  ///< eye position (unit: m)
  Vec3 target{0.0, 0.0, 0.0};     ///< point the camera looks at (unit: m); the image centre
  Vec3 up{0.0, 0.0, 1.0};         ///< world direction that appears upwards in the image
  double fovY = 0.6981317007977318;  ///< vertical field of view, perspective only (unit: rad; 40 deg)
  double pixelsPerMetre = 1000.0;    ///< image scale, orthographic only (unit: px/m)
  int width = 1280;                  ///< image width (unit: px)
  int height = 720;                  ///< image height (unit: px)

  /// Checks sizes (1..16384 px), fov (0..179 deg), scale (> 0) and that position, target and
  /// up define a frame. The message names the bad field and its allowed range.
  std::expected<void, std::string> validate() const;

  /// Unit viewing direction (from position towards target).
  Vec3 forward() const;
  /// Unit image-right direction in the world.
  Vec3 right() const;
  /// Unit image-up direction in the world (orthogonal to forward and right).
  Vec3 trueUp() const;
  /// Focal length (unit: px): image-plane scale at depth 1 m for perspective
  /// (height / 2 / tan(fovY / 2)).
  double focalPixels() const;
  /// Image scale at a given depth (unit: px/m): focalPixels() / depth for perspective,
  /// pixelsPerMetre for orthographic.
  double pixelsPerMetreAt(double depth) const;

  /// Projects a world point into the image.
  ProjectedPoint project(const Vec3& world) const;
  /// The ray through an image position (unit: px). For orthographic cameras the origin lies on
  /// the plane through `position` perpendicular to the viewing direction.
  Ray unproject(const Eigen::Vector2d& pixel) const;
  /// The world point at image position `pixel` and depth `depth` (unit: m).
  Vec3 unproject(const Eigen::Vector2d& pixel, double depth) const;

  /// World -> view (OpenGL convention: camera at the origin looking down -z, y up).
  Eigen::Matrix4d viewMatrix() const;
  /// View -> clip (OpenGL convention) with the given near and far distances (unit: m).
  Eigen::Matrix4d projectionMatrix(double nearPlane, double farPlane) const;

  /// Perspective side view as for the drop tower: looks along +y from `distance` metres in
  /// front of `target` (world +x to the right, +z up), vertical field of view `fovYDeg`.
  static Camera sideView(const Vec3& target, double distance, double fovYDeg = 30.0,
                         int width = 1280, int height = 720);
  /// Orthographic front view as for the piling box photograph: looks along +y at `target`
  /// (world +x to the right, +z up) with a fixed scale `pixelsPerMetre`.
  static Camera frontView(const Vec3& target, double pixelsPerMetre, int width = 1280,
                          int height = 720);
  /// Perspective view on a sphere around `target`: azimuth measured from -y towards +x,
  /// elevation above the xy plane (unit: deg).
  static Camera orbitView(const Vec3& target, double distance, double azimuthDeg,
                          double elevationDeg, double fovYDeg = 40.0, int width = 1280,
                          int height = 720);
};

}  // namespace dem::render
