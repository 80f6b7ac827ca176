// Camera model. The same formulas are used by the GL matrices and by project()/unproject(), so
// what instruments measure in a rendered image and what the camera predicts agree exactly.
#include "render/camera.hpp"

#include <cmath>
#include <numbers>

namespace dem::render {

namespace {
constexpr double cDeg = std::numbers::pi / 180.0;
}

std::expected<void, std::string> Camera::validate() const {
  if (width < 1 || width > 16384 || height < 1 || height > 16384) {
    return std::unexpected("Camera: width/height " + std::to_string(width) + "x" +
                           std::to_string(height) + " out of range 1..16384 px");
  }
  if (!position.allFinite() || !target.allFinite() || !up.allFinite()) {
    return std::unexpected(std::string("Camera: position, target and up must be finite"));
  }
  const Vec3 d = target - position;
  if (d.norm() < 1e-12) {
    return std::unexpected(std::string("Camera: target must differ from position"));
  }
  if (up.norm() < 1e-12 || d.normalized().cross(up.normalized()).norm() < 1e-9) {
    return std::unexpected(std::string("Camera: up must be non-zero and not parallel to the viewing direction"));
  }
  if (projection == Projection::Perspective && !(fovY > 0.0 && fovY < 179.0 * cDeg)) {
    return std::unexpected("Camera: fovY " + std::to_string(fovY / cDeg) +
                           " deg out of range (0, 179) deg");
  }
  if (projection == Projection::Orthographic && !(pixelsPerMetre > 0.0 && std::isfinite(pixelsPerMetre))) {
    return std::unexpected("Camera: pixelsPerMetre " + std::to_string(pixelsPerMetre) +
                           " must be > 0");
  }
  return {};
}

Vec3 Camera::forward() const { return (target - position).normalized(); }
Vec3 Camera::right() const { return forward().cross(up).normalized(); }
Vec3 Camera::trueUp() const { return right().cross(forward()); }

double Camera::focalPixels() const { return 0.5 * height / std::tan(0.5 * fovY); }

double Camera::pixelsPerMetreAt(double depth) const {
  return projection == Projection::Perspective ? focalPixels() / depth : pixelsPerMetre;
}

ProjectedPoint Camera::project(const Vec3& world) const {
  const Vec3 rel = world - position;
  const double x = rel.dot(right());
  const double y = rel.dot(trueUp());
  const double z = rel.dot(forward());
  const double s = projection == Projection::Perspective ? focalPixels() / z : pixelsPerMetre;
  return {Eigen::Vector2d(0.5 * width + s * x, 0.5 * height - s * y), z};
}

Ray Camera::unproject(const Eigen::Vector2d& pixel) const {
  const double dx = pixel.x() - 0.5 * width;
  const double dy = 0.5 * height - pixel.y();
  if (projection == Projection::Perspective) {
    const double f = focalPixels();
    const Vec3 dir = (forward() + right() * (dx / f) + trueUp() * (dy / f)).normalized();
    return {position, dir};
  }
  return {position + right() * (dx / pixelsPerMetre) + trueUp() * (dy / pixelsPerMetre), forward()};
}

Vec3 Camera::unproject(const Eigen::Vector2d& pixel, double depth) const {
  const double dx = pixel.x() - 0.5 * width;
  const double dy = 0.5 * height - pixel.y();
  const double s = 1.0 / pixelsPerMetreAt(depth);
  return position + forward() * depth + right() * (dx * s) + trueUp() * (dy * s);
}

Eigen::Matrix4d Camera::viewMatrix() const {
  const Vec3 f = forward(), r = right(), u = trueUp();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(position);
  m(1, 3) = -u.dot(position);
  m(2, 3) = f.dot(position);
  return m;
}

Eigen::Matrix4d Camera::projectionMatrix(double n, double f) const {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  const double aspect = static_cast<double>(width) / height;
  if (projection == Projection::Perspective) {
    const double t = 1.0 / std::tan(0.5 * fovY);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2.0 * f * n / (f - n);
    p(3, 2) = -1.0;
  } else {
    p(0, 0) = 2.0 * pixelsPerMetre / width;
    p(1, 1) = 2.0 * pixelsPerMetre / height;
    p(2, 2) = -2.0 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1.0;
  }
  return p;
}

Camera Camera::sideView(const Vec3& target, double distance, double fovYDeg, int width,
                        int height) {
  Camera c;
  c.projection = Projection::Perspective;
  c.target = target;
  c.position = target - Vec3(0.0, distance, 0.0);
  c.up = Vec3::UnitZ();
  c.fovY = fovYDeg * cDeg;
  c.width = width;
  c.height = height;
  return c;
}

Camera Camera::frontView(const Vec3& target, double pixelsPerMetre, int width, int height) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.target = target;
  c.position = target - Vec3(0.0, 1.0, 0.0);
  c.up = Vec3::UnitZ();
  c.pixelsPerMetre = pixelsPerMetre;
  c.width = width;
  c.height = height;
  return c;
}

Camera Camera::orbitView(const Vec3& target, double distance, double azimuthDeg,
                         double elevationDeg, double fovYDeg, int width, int height) {
  const double az = azimuthDeg * cDeg, el = elevationDeg * cDeg;
  Camera c;
  c.projection = Projection::Perspective;
  c.target = target;
  c.position = target + distance * Vec3(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el),
                                        std::sin(el));
  c.up = Vec3::UnitZ();
  c.fovY = fovYDeg * cDeg;
  c.width = width;
  c.height = height;
  return c;
}

}  // namespace dem::render
