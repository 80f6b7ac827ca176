// Random numbers and distributions against closed forms and statistics.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "particles/distributions.hpp"
#include "particles/random.hpp"

using namespace dem::particles;

namespace {

double normalPdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); }
double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// Closed-form moments of N(mu, sd) truncated to [lo, hi] (written here, independent of the library).
void truncatedMoments(double mu, double sd, double lo, double hi, double& mean, double& stdev) {
  const double a = (lo - mu) / sd, b = (hi - mu) / sd;
  const double z = normalCdf(b) - normalCdf(a);
  const double r = (normalPdf(a) - normalPdf(b)) / z;
  mean = mu + sd * r;
  stdev = sd * std::sqrt(1.0 + (a * normalPdf(a) - b * normalPdf(b)) / z - r * r);
}

}  // namespace

TEST_CASE("soil volume distribution: mean and SD of the volumes match the request", "[model]") {
  VolumeSizeDistribution d;  // 2.4-3.0 mm, q = size^3 ~ N(mid, range/6)
  const auto q = d.cubeDistribution();
  REQUIRE(q.has_value());
  const double q0 = std::pow(2.4e-3, 3), q1 = std::pow(3.0e-3, 3);
  CHECK(q->lo == Approx(q0));
  CHECK(q->hi == Approx(q1));
  double mean = 0, sd = 0;
  truncatedMoments(q->mean, q->sd, q->lo, q->hi, mean, sd);
  Rng rng(2024);
  const int n = 40000;
  double s1 = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double v = q->sample(rng);
    if (v < q0 || v > q1) FAIL("sample " << v << " outside [" << q0 << ", " << q1 << "]");
    s1 += v;
    s2 += v * v;
  }
  const double m = s1 / n, var = s2 / n - m * m;
  // 5 standard errors: SE(mean) = sd / sqrt(n), SE(sd) ~ sd / sqrt(2n).
  CHECK(std::abs(m - mean) < 5.0 * sd / std::sqrt(n));
  CHECK(std::abs(std::sqrt(var) - sd) < 5.0 * sd / std::sqrt(2.0 * n));
  // The library's own closed forms agree with the ones above.
  CHECK(q->truncatedMean() == Approx(mean).epsilon(1e-12));
  CHECK(q->truncatedSd() == Approx(sd).epsilon(1e-10));
}

TEST_CASE("truncated normal: asymmetric and far-tail truncation", "[model]") {
  for (const TruncatedNormal t : {TruncatedNormal{1.0, 0.2, 0.9, 1.6}, TruncatedNormal{0.0, 1.0, 3.0, 5.0},
                                  TruncatedNormal{0.0, 1.0, -6.0, -4.0}}) {
    REQUIRE(t.validate().has_value());
    double mean = 0, sd = 0;
    truncatedMoments(t.mean, t.sd, t.lo, t.hi, mean, sd);
    Rng rng(7);
    const int n = 20000;
    double s1 = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double v = t.sample(rng);
      if (v < t.lo || v > t.hi) FAIL("sample " << v << " outside the bounds");
      s1 += v;
      s2 += v * v;
    }
    const double m = s1 / n;
    CHECK(std::abs(m - mean) < 5.0 * sd / std::sqrt(n));
    CHECK(std::abs(std::sqrt(s2 / n - m * m) - sd) < 6.0 * sd / std::sqrt(2.0 * n));
    // Quantiles invert the truncated CDF.
    for (double p : {0.1, 0.5, 0.9}) {
      const double x = t.quantile(p);
      const double a = normalCdf((t.lo - t.mean) / t.sd), b = normalCdf((t.hi - t.mean) / t.sd);
      CHECK((normalCdf((x - t.mean) / t.sd) - a) / (b - a) == Approx(p).margin(1e-6));
    }
  }
  CHECK_FALSE(TruncatedNormal{1.0, -0.1, 0.0, 2.0}.validate().has_value());
  CHECK_FALSE(TruncatedNormal{1.0, 0.1, 2.0, 0.0}.validate().has_value());
  CHECK(TruncatedNormal{1.0, 0.0, 0.0, 2.0}.quantile(0.3) == 1.0);
}

TEST_CASE("random streams are reproducible from the seed", "[model]") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = uniform01(a);
    CHECK(x == uniform01(b));
    CHECK(x > 0.0);
    CHECK(x < 1.0);
  }
  // std::mt19937_64's 10000th output for the default seed is fixed by the standard.
  Rng d;
  d.discard(9999);
  CHECK(d() == 9981545732273789042ULL);
  CHECK(uniform01(a) != uniform01(c));
  for (std::uint64_t n : {1ULL, 3ULL, 7ULL, 1000ULL}) {
    for (int i = 0; i < 100; ++i) CHECK(uniformIndex(a, n) < n);
  }
}

TEST_CASE("uniform rotations are uniform on SO(3)", "[model]") {
  // For the Haar measure E[R] = 0, E[R_ij^2] = 1/3 and the rotation angle has the CDF
  // F(theta) = (theta - sin theta) / pi.
  Rng rng(99);
  const int n = 30000;
  dem::Mat3 mean = dem::Mat3::Zero(), sq = dem::Mat3::Zero();
  const std::vector<double> thetas{0.5, 1.0, 1.5, 2.0, 2.5, 3.0};
  std::vector<int> below(thetas.size(), 0);
  for (int i = 0; i < n; ++i) {
    const dem::Quat q = uniformRotation(rng);
    if (std::abs(q.norm() - 1.0) > 1e-12) FAIL("not a unit quaternion");
    const dem::Mat3 r = q.toRotationMatrix();
    mean += r / n;
    sq += r.cwiseProduct(r) / n;
    const double angle = 2.0 * std::acos(std::min(1.0, std::abs(q.w())));
    for (std::size_t k = 0; k < thetas.size(); ++k) below[k] += angle <= thetas[k];
  }
  CHECK(mean.cwiseAbs().maxCoeff() < 5.0 * std::sqrt(1.0 / 3.0 / n));
  CHECK((sq.array() - 1.0 / 3.0).abs().maxCoeff() < 0.015);
  for (std::size_t k = 0; k < thetas.size(); ++k) {
    const double f = (thetas[k] - std::sin(thetas[k])) / std::numbers::pi;
    CHECK(static_cast<double>(below[k]) / n == Approx(f).margin(5.0 * std::sqrt(f * (1 - f) / n) + 1e-4));
  }
}
