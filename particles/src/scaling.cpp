#include "particles/scaling.hpp"

#include <algorithm>
#include <limits>

namespace dem::particles {

ClumpTemplate scaleTemplate(const ClumpTemplate& t, double s) {
  ClumpTemplate out = t;
  for (Vec3& c : out.centres) c *= s;
  for (double& r : out.radii) r *= s;
  return out;
}

MassProperties scaleMassProperties(const MassProperties& mp, double s) {
  MassProperties out = mp;
  const double s3 = s * s * s, s5 = s3 * s * s;
  out.volume *= s3;
  out.mass *= s3;
  out.centreOfMass *= s;
  out.inertia *= s5;
  out.principalMoments *= s5;
  return out;
}

Vec3 axisExtents(const ClumpTemplate& t) {
  if (t.size() == 0) return Vec3::Zero();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (std::size_t i = 0; i < t.size(); ++i) {
    lo = lo.cwiseMin(t.centres[i] - Vec3::Constant(t.radii[i]));
    hi = hi.cwiseMax(t.centres[i] + Vec3::Constant(t.radii[i]));
  }
  return hi - lo;
}

double boundingRadius(const ClumpTemplate& t) {
  double r = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) r = std::max(r, t.centres[i].norm() + t.radii[i]);
  return r;
}

}  // namespace dem::particles
