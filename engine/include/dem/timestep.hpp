#pragma once
/// Critical time steps from the materials (physics.md 5.3).
#include <expected>
#include <string>

#include "dem/material.hpp"

namespace dem {

/// Rayleigh time step T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (EDEM "Estimate Simulation
/// Time"; physics.md 5.3) for the smallest element radius `radius` (unit: m). Returns s.
double rayleighTimeStep(const Material& m, double radius);

/// Hertz contact time t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5) (physics.md 5.3) for effective mass
/// mStar (kg), effective radius rStar (m), effective modulus eStar (Pa) and impact speed v (m/s).
double hertzContactTime(double mStar, double rStar, double eStar, double speed);

/// Effective modulus E* of two materials: 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j (physics.md 1.1) (unit: Pa).
double effectiveYoungs(const Material& a, const Material& b);

/// Effective shear modulus G*: 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j (physics.md 1.1) (unit: Pa).
double effectiveShear(const Material& a, const Material& b);

/// Checks dt (s) against maxFraction * rayleighTimeStep(m, radius). The error message gives the
/// Rayleigh step and the largest allowed dt, e.g. "time step 1e-4 s exceeds 0.4 x Rayleigh step
/// 3.1e-5 s; use <= 1.2e-5 s".
std::expected<void, std::string> checkTimeStep(double dt, const Material& m, double radius,
                                               double maxFraction = 0.4);

}  // namespace dem
