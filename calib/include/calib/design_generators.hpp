#pragma once
/// Design generators: factorials, Plackett-Burman, Box-Behnken, central composite, steepest
/// ascent and single-factor sweeps. All return runs in deterministic standard order (factor A
/// changes fastest in factorials); randomise afterwards with Design::randomiseRunOrder.
#include "calib/design.hpp"
#include "calib/response_surface.hpp"

#include <expected>
#include <string>
#include <vector>

namespace dem::calib {

/// Full two-level factorial 2^k (k = 1..20), Yates order (A fastest).
std::expected<Design, std::string> fullFactorial2(std::vector<Factor> factors, int centrePoints = 0);
/// Full three-level factorial 3^k (k = 1..12), levels -1, 0, +1, A fastest.
std::expected<Design, std::string> fullFactorial3(std::vector<Factor> factors);

/// Fractional factorial 2^(k-p). The first k-p factors form a full factorial; each generator
/// defines one of the remaining p factors, in order, as a signed product of base factors, in
/// letters A, B, C ...: e.g. for k = 5, p = 2 {"D=AB", "E=-AC"} (or "D = A*B"). Letters are the
/// factors' positions. Errors name a malformed generator or a letter out of range.
std::expected<Design, std::string> fractionalFactorial(std::vector<Factor> factors,
                                                       const std::vector<std::string>& generators,
                                                       int centrePoints = 0);

/// A word of a defining relation: a sign and a set of factor letters (e.g. -ABCE).
struct DefiningWord {
  int sign = 1;              ///< +1 or -1
  std::string letters;       ///< factor letters in alphabetical order, e.g. "ABCE"
};
/// The full defining relation I = ... of a set of generators: all 2^p - 1 products of the
/// generator words (each generator "D=ABC" is the word ABCD).
std::expected<std::vector<DefiningWord>, std::string>
definingRelation(const std::vector<std::string>& generators);
/// The aliases of an effect (e.g. "A" or "AB") under a defining relation: the effect times each
/// word, as signed words.
std::vector<DefiningWord> aliasesOf(const std::string& effect, const std::vector<DefiningWord>& relation);

/// Plackett-Burman screening design with N = 8, 12, 16, 20, 24 runs for k <= N-1 factors.
/// N = 12, 20, 24: cyclic shifts of the generator rows of Plackett & Burman (1946) plus a row of
/// -1; N = 8, 16: the Sylvester-Hadamard matrix without its column of ones. Column j is the
/// j-th column of the N x (N-1) matrix.
std::expected<Design, std::string> plackettBurman(std::vector<Factor> factors, int runs, int centrePoints = 0);

/// Box-Behnken design (Box & Behnken 1960) for k = 3..7 factors plus centre points.
/// k = 3, 4, 5: every factor pair at (+-1, +-1), others 0 (12, 24, 40 edge runs);
/// k = 6: 2^3 runs on each of the 6 blocks {ABD, BCE, CDF, ADE, BEF, ACF} (48 runs);
/// k = 7: 2^3 runs on each of the 7 blocks of the balanced incomplete block design
///        {ABD, BCE, CDF, DEG, AEF, BFG, ACG} (56 runs).
std::expected<Design, std::string> boxBehnken(std::vector<Factor> factors, int centrePoints);

/// Choice of the axial distance of a central composite design.
enum class CcdAlpha {
  Rotatable,    ///< alpha = (2^k)^(1/4) (k factorial points)
  FaceCentred,  ///< alpha = 1
  Spherical,    ///< alpha = sqrt(k): axial points on the sphere of the factorial corners
  Custom        ///< alpha = CcdOptions::alpha
};
/// Options of a central composite design.
struct CcdOptions {
  CcdAlpha alphaKind = CcdAlpha::Rotatable;  ///< how alpha is chosen
  double alpha = 1.0;                        ///< axial distance in coded units, Custom only (> 0)
  int centrePoints = 6;                      ///< runs at the centre (>= 0)
};
/// Central composite design: 2^k factorial corners (k = 2..10), 2k axial points at +-alpha and
/// centre points. Factor low/high are the natural values at coded -1/+1 (not at +-alpha).
std::expected<Design, std::string> centralComposite(std::vector<Factor> factors, const CcdOptions& options = {});

/// Path of steepest ascent from a first-order model y = b0 + sum b_j x_j in coded units.
/// The factor with the largest |b_j| moves `stepCoded` coded units per step; the others move
/// stepCoded * b_j / |b_max| (Montgomery, Design and Analysis of Experiments, 11.2). Step 0 is
/// the centre; steps 1..steps follow. `descend` walks the opposite way (steepest descent).
std::expected<Design, std::string> steepestAscentPath(std::vector<Factor> factors,
                                                      const std::vector<double>& linearCoefficients,
                                                      double stepCoded, int steps, bool descend = false);
/// Path of steepest ascent from a fitted surface: its main-effect coefficients (terms A, B ...)
/// give the direction at the centre, as above (a quadratic surface gives the gradient at 0).
std::expected<Design, std::string> steepestAscentPath(const ResponseSurface& surface, double stepCoded, int steps,
                                                      bool descend = false);
/// Path of steepest ascent given explicitly in natural units: a start and a step per factor
/// (unit: each factor's); point i = start + i * step, i = 0..steps-1. Factors get low = start,
/// high = start + step, so point i has coded value 2i - 1. For a path that is not evenly stepped
/// (the paper's Table 2: sigma_c 1000, 1800, 2600, 3400, 4000) use designFromNatural().
std::expected<Design, std::string> explicitPath(std::vector<std::string> names, const std::vector<double>& start,
                                                const std::vector<double>& step, int steps);

/// Single-factor sweep over the given natural levels (>= 2, in the order given); the factor is
/// coded from min -> -1 to max -> +1.
std::expected<Design, std::string> singleFactorSweep(std::string name, const std::vector<double>& levels,
                                                     int replicates = 1);

}  // namespace dem::calib
