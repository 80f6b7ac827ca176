#include "dem/timestep.hpp"

#include <fmt/format.h>

#include <cmath>

namespace dem {

double rayleighTimeStep(const Material& m, double radius) {
  // T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (physics.md 5.3).
  return M_PI * radius * std::sqrt(m.density / m.shearModulus) / (0.1631 * m.poisson + 0.8766);
}

double hertzContactTime(double mStar, double rStar, double eStar, double speed) {
  // t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5) (physics.md 5.3).
  return 2.87 * std::pow(mStar * mStar / (rStar * eStar * eStar * speed), 0.2);
}

double effectiveYoungs(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngsModulus() + (1.0 - b.poisson * b.poisson) / b.youngsModulus());
}

double effectiveShear(const Material& a, const Material& b) {
  return 1.0 / ((2.0 - a.poisson) / a.shearModulus + (2.0 - b.poisson) / b.shearModulus);
}

std::expected<void, std::string> checkTimeStep(double dt, const Material& m, double radius, double maxFraction) {
  if (!(dt > 0.0)) return std::unexpected(fmt::format("time step {:g} s must be > 0", dt));
  const double tr = rayleighTimeStep(m, radius);
  if (dt > maxFraction * tr) {
    return std::unexpected(fmt::format("time step {:.3g} s exceeds {:g} x Rayleigh step {:.3g} s (material '{}', radius {:.3g} m); use <= {:.3g} s",
                                       dt, maxFraction, tr, m.name, radius, maxFraction * tr));
  }
  return {};
}

}  // namespace dem
