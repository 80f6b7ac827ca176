#pragma once
// Test scenes built directly as WorldView objects over owned vectors (no World needed).
#include <vector>

#include "dem/world_view.hpp"
#include "render/scene_renderer.hpp"

namespace dem::render::test {

struct Scene {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<BodyIndex> body;
  std::vector<MaterialId> material;
  std::vector<Vec3> bodyPosition, bodyVelocity, bodyOmega;
  std::vector<Quat> bodyOrientation;
  std::vector<double> bodyMass;
  std::vector<std::uint8_t> bodyFixed;
  std::vector<WallView> walls;

  /// Adds a lone sphere (its own body); returns its index.
  int add(const Vec3& p, double r, const Vec3& v = Vec3::Zero(), MaterialId m = 0) {
    position.push_back(p);
    radius.push_back(r);
    body.push_back(static_cast<BodyIndex>(bodyMass.size()));
    material.push_back(m);
    bodyPosition.push_back(p);
    bodyVelocity.push_back(v);
    bodyOmega.push_back(Vec3::Zero());
    bodyOrientation.push_back(Quat::Identity());
    bodyMass.push_back(1.0);
    bodyFixed.push_back(0);
    return static_cast<int>(position.size()) - 1;
  }

  WorldView view() const {
    WorldView v;
    v.spheres.position = position;
    v.spheres.radius = radius;
    v.spheres.body = body;
    v.spheres.material = material;
    v.bodies.position = bodyPosition;
    v.bodies.orientation = bodyOrientation;
    v.bodies.velocity = bodyVelocity;
    v.bodies.angularVelocity = bodyOmega;
    v.bodies.mass = bodyMass;
    v.bodies.fixed = bodyFixed;
    v.walls = walls;
    return v;
  }
};

/// One renderer for the whole test executable (creating one compiles shaders).
inline SceneRenderer& sharedRenderer() {
  static SceneRenderer r = [] {
    auto made = SceneRenderer::create();
    if (!made) throw std::runtime_error(made.error());
    return std::move(*made);
  }();
  return r;
}

}  // namespace dem::render::test
