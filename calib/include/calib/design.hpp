#pragma once
/// Experimental designs: factors with coded <-> natural units and a table of runs.
///
/// A design stores its runs in coded units (low = -1, high = +1, centre = 0) in standard order;
/// natural units follow from each factor's low/high. The execution order is a separate
/// permutation (identity unless randomised with a seed), so the standard order stays available
/// for analysis and the campaign runner can execute in run order.
#include <Eigen/Core>

#include <cstdint>
#include <expected>
#include <string>
#include <vector>

namespace dem::calib {

/// One factor of a design: a name and the natural values that code to -1 and +1.
struct Factor {
  std::string name;   ///< column name, with its unit as in shared/data/paper (e.g. "gamma_J_m2")
  double low = -1.0;  ///< natural value at coded -1 (unit: the factor's)
  double high = 1.0;  ///< natural value at coded +1 (unit: the factor's); may be < low

  /// Factor from a centre and a step (natural value at coded +1 minus centre).
  static Factor fromCentreStep(std::string name, double centre, double step);
  /// Natural value at coded 0 (unit: the factor's).
  double centre() const { return 0.5 * (low + high); }
  /// Half the range: natural change per coded unit (unit: the factor's).
  double halfRange() const { return 0.5 * (high - low); }
  /// Coded -> natural: centre + coded * halfRange.
  double toNatural(double coded) const { return centre() + coded * halfRange(); }
  /// Natural -> coded: (natural - centre) / halfRange.
  double toCoded(double natural) const { return (natural - centre()) / halfRange(); }
};

/// A table of runs over a set of factors, in coded and natural units.
struct Design {
  std::string kind;               ///< generator name, e.g. "Box-Behnken (k=5, 6 centre points)"
  std::vector<Factor> factors;    ///< one per column of `coded`
  Eigen::MatrixXd coded;          ///< runs x factors, coded units, standard order
  std::vector<int> runOrder;      ///< execution order: runOrder[i] = standard-order row of run i

  /// Number of runs (rows).
  int runCount() const { return static_cast<int>(coded.rows()); }
  /// Number of factors (columns).
  int factorCount() const { return static_cast<int>(coded.cols()); }
  /// The runs in natural units (runs x factors, standard order).
  Eigen::MatrixXd natural() const;
  /// Number of runs at the design centre (every coded value 0 within 1e-12).
  int centrePointCount() const;
  /// Replaces runOrder with a seeded random permutation (mt19937_64 + Fisher-Yates, so the
  /// same seed gives the same order on every platform).
  void randomiseRunOrder(std::uint64_t seed);
  /// CSV text: header `run,std_order,<name>...,<name>_coded...`, one line per run in run order
  /// (standard order if runOrder does not hold one entry per run),
  /// natural values then coded values, printed with 17 significant digits (round-trips).
  std::string toCsv() const;
  /// Parses what toCsv() writes. Each factor's low/high is recovered from its natural and coded
  /// columns (a linear map checked on every row); an error names the column at fault.
  static std::expected<Design, std::string> fromCsv(const std::string& csvText);
};

/// Builds a design from coded runs (identity run order); checks sizes.
std::expected<Design, std::string> makeDesign(std::string kind, std::vector<Factor> factors,
                                              Eigen::MatrixXd coded);
/// Builds a design from runs given in natural units (e.g. the paper's Table 2 path).
std::expected<Design, std::string> designFromNatural(std::string kind, std::vector<Factor> factors,
                                                     const Eigen::MatrixXd& natural);

/// The design repeated `replicates` times (1..1000) as whole copies in standard order (copy c
/// holds rows c*n .. c*n+n-1); the run order is the identity (randomise afterwards if wanted).
std::expected<Design, std::string> replicateDesign(const Design& design, int replicates);

}  // namespace dem::calib
