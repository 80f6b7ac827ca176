#pragma once
/// Engine verification cases (issue #3): each case builds its own World at a published or
/// analytic set-up, measures a quantity and compares it with an independent expectation
/// (closed form, conservation law or published value). `seedlab verify` prints them as a table;
/// tests/engine/verification_test.cpp runs the same cases, so the set-ups live here only.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace dem::verify {

/// One verification case (a set-up that yields one or more CaseResult rows).
struct CaseInfo {
  std::string name;         ///< e.g. "chung_ooi_1"; what --filter matches
  std::string description;  ///< one line: the set-up
  bool slow = false;        ///< skipped by RunOptions::quick
};

/// One checked quantity of a case.
struct CaseResult {
  std::string name;          ///< the case (CaseInfo::name)
  std::string quantity;      ///< what was measured, e.g. "delta_max (glass)"
  double expected = 0.0;     ///< (unit: `unit`)
  std::string source;        ///< where `expected` comes from, e.g. "Chung & Ooi 2011 test 1"
  double obtained = 0.0;     ///< (unit: `unit`); NaN when the case could not run
  /// |obtained - expected| / |expected|; when expected == 0 it is the absolute error
  /// |obtained| (unit: `unit`) and `tolerance` is absolute too.
  double relError = 0.0;
  double tolerance = 0.0;    ///< pass when relError <= tolerance (same convention as relError)
  bool pass = false;
  std::string unit;          ///< e.g. "m", "N", "-" (dimensionless)
  std::string detail;        ///< extra context: the worst point of a sweep, or why the case failed
  double seconds = 0.0;      ///< wall-clock time of the whole case the row belongs to (unit: s)
};

/// Called before each case runs: the case, its 0-based position and the number of cases to run.
using ProgressFn = std::function<void(const CaseInfo& info, std::size_t index, std::size_t count)>;

/// Which cases to run and how to judge them.
struct RunOptions {
  std::string filter;            ///< run cases whose name contains this substring (empty = all)
  bool quick = false;            ///< skip the cases marked slow
  double toleranceScale = 1.0;   ///< multiplies every tolerance (a test hook: << 1 must make cases fail)
};

/// Every case, in the order runCases runs them.
std::vector<CaseInfo> listCases();

/// Runs the cases whose name contains `filter` (all if empty); one row per checked quantity.
/// A case that cannot run (a StepError, a broken precondition) yields a failing row saying why.
std::vector<CaseResult> runCases(const std::string& filter = {}, const ProgressFn& progress = {});
std::vector<CaseResult> runCases(const RunOptions& options, const ProgressFn& progress = {});

/// Whether a case name matches a filter: empty matches all; else any comma-separated part is a substring.
bool matchesFilter(const std::string& name, const std::string& filter);

/// |obtained - expected| / |expected|, or |obtained - expected| when expected == 0; NaN stays NaN.
double relativeError(double obtained, double expected);

/// A row with relError and pass computed from the values (pass = relError <= tolerance; NaN fails).
CaseResult makeResult(std::string name, std::string quantity, double expected, double obtained, double tolerance,
                      std::string source, std::string unit, std::string detail = {});

}  // namespace dem::verify
