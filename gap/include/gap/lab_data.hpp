#pragma once
/// Lab data sets: measured quantities per rig, seed and condition, with replicates (or mean,
/// SD and n), optional curves and photographs. A plain JSON (or CSV) file a person can fill in
/// from a lab notebook; the format is documented in gap/README.md
/// and at loadLabData().
#include <cstdint>
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::gap {

/// The rigs a lab data set may name: the five apparatus of the paper plus the sphere check.
const std::vector<std::string>& knownRigs();

/// One measured quantity: which rig, which seed, which condition, what, in which unit.
struct Quantity {
  std::string rig;        ///< one of knownRigs(), e.g. "drop_tower"
  std::string seed;       ///< seed kind, e.g. "soybean" ("soil" for the direct shear box)
  std::string condition;  ///< free text, e.g. "normal_load=100kPa"; "" for the rig's default
  std::string name;       ///< quantity name, e.g. "restitution"
  std::string unit;       ///< unit text, e.g. "1", "deg", "mm", "kPa"
  /// "rig/seed/condition/name", the key used in reports.
  std::string key() const;
  bool operator==(const Quantity& o) const = default;
};

/// A named x-range of a curve (e.g. "pre-peak" of a shear curve). x in the curve's x unit.
struct CurveSegment {
  std::string name;  ///< e.g. "pre-peak", "peak", "residual", "impact", "flight", "slope-lower"
  double xFrom = 0.0;  ///< first x of the segment (unit: curve x unit)
  double xTo = 0.0;    ///< last x of the segment (unit: curve x unit)
};

/// A measured (or simulated) curve: shear stress against displacement, a tracked trajectory
/// (height against time), a heap profile (height against position).
struct Curve {
  std::string kind;    ///< "shear" | "bounce" | "profile" (selects the default segments)
  std::string xName;   ///< e.g. "displacement"
  std::string xUnit;   ///< e.g. "mm"
  std::string yName;   ///< e.g. "shear_stress"
  std::string yUnit;   ///< e.g. "kPa"
  std::vector<double> x;    ///< abscissa, increasing (unit: xUnit)
  std::vector<double> y;    ///< ordinate (unit: yUnit)
  std::vector<double> ySd;  ///< optional SD of y over replicates, same length as y (unit: yUnit)
  std::vector<CurveSegment> segments;  ///< named segments; empty: defaultSegments() is used
};

/// One observation: a quantity and its replicate values or summary.
struct Observation {
  Quantity q;                  ///< what was measured
  std::vector<double> values;  ///< replicate values (unit: q.unit); may be empty when only a summary is known
  double mean = 0.0;           ///< mean over replicates (unit: q.unit)
  double sd = 0.0;             ///< sample SD over replicates (unit: q.unit)
  int n = 0;                   ///< number of replicates
  bool sdAssumed = false;      ///< true when sd is not measured but set from LabDataSet::defaultCv
  std::vector<Curve> curves;   ///< optional curves (e.g. one mean shear curve)
  std::vector<std::string> photographs;  ///< optional photograph paths (relative to the file)
  std::string note;            ///< free text from the notebook
};

/// A whole lab data set.
struct LabDataSet {
  std::string name;            ///< a title, e.g. "Paper lab data (Table 7-9)"
  std::string source;          ///< where it comes from (a citation, a notebook)
  double defaultCv = 0.10;     ///< CV (SD / mean, unit: 1) assumed where an SD is not stated
  std::vector<Observation> obs;  ///< the observations
  /// The quantities, in the order of obs.
  std::vector<Quantity> quantities() const;
  /// Index of the observation of quantity q, or -1.
  int find(const Quantity& q) const;
};

/// The dimension a unit measures ("length", "angle", "stress", "dimensionless", "time"), or ""
/// for an unknown unit.
std::string unitDimension(const std::string& unit);

/// The dimension a known quantity name must have ("" for a name the table does not know).
std::string quantityDimension(const std::string& name);

/// Checks a data set: known rigs, non-empty names, n >= 1, sd >= 0, finite values, units that
/// fit their quantity, one unit per (rig, quantity) across seeds and conditions, curve lengths.
/// The error names `origin` (a file name) and the offending observation and field.
std::expected<void, std::string> validateLabData(const LabDataSet& data, const std::string& origin = "lab data");

/// Fills mean/sd/n from values where values are given; sets sd = defaultCv * |mean| (and
/// sdAssumed) where sd is missing. Called by the loaders.
void completeSummaries(LabDataSet& data);

/// Parses the JSON layout (see loadLabData) from an in-memory document.
std::expected<LabDataSet, std::string> labDataFromJson(const nlohmann::json& j, const std::string& origin = "lab data");
/// The JSON layout of a data set (round-trips through labDataFromJson).
nlohmann::json labDataToJson(const LabDataSet& data);

/// Loads a lab data set from a .json or .csv file, validated.
///
/// JSON: {"format": "seedlab-lab-data/1", "name": "...", "source": "...", "default_cv": 0.1,
///        "observations": [{"rig": "drop_tower", "seed": "soybean", "condition": "",
///          "quantity": "restitution", "unit": "1",
///          "values": [0.19, 0.2, ...]            (replicates)  or
///          "mean": 0.193, "sd": 0.02, "n": 5     (summary; "sd" may be left out),
///          "curves": [{"kind": "shear", "x_name": "displacement", "x_unit": "mm",
///                      "y_name": "shear_stress", "y_unit": "kPa", "x": [...], "y": [...],
///                      "y_sd": [...], "segments": [{"name": "peak", "x_from": 2, "x_to": 4}]}],
///          "photographs": ["img/heap1.png"], "note": "..."}]}
/// CSV: a header line naming the columns rig,seed,condition,quantity,unit then either
///   value (one replicate per row; rows with the same rig/seed/condition/quantity are pooled,
///   or several value columns value1,value2,... on one row) or mean,sd,n (sd may be empty).
///   Lines starting with '#' are comments.
/// Errors name the file, the observation (or CSV line) and the field.
std::expected<LabDataSet, std::string> loadLabData(const std::filesystem::path& path);

/// Writes a data set as the JSON layout (atomic: temporary file then rename).
std::expected<void, std::string> saveLabData(const LabDataSet& data, const std::filesystem::path& path);

/// Converts ../shared/data/paper/lab_measurements.json (the paper's lab means) into a data set.
/// The paper states means only: n comes from each rig's "replicates", and the SD is assumed as
/// defaultCv * mean (sdAssumed = true, visible in the file). Quantities: drop_tower/restitution,
/// tilting_box/static_friction, ramp_45/distance (mm), direct_shear/peak_shear_stress (kPa,
/// seed "soil"). The piling angle is withheld by the paper's data file and is not converted.
std::expected<LabDataSet, std::string> convertPaperLabData(const std::filesystem::path& labMeasurementsJson,
                                                           double defaultCv = 0.10);

/// The default named segments of a curve: shear: pre-peak / peak / residual around the peak;
/// bounce: impact (around the lowest point) / flight; profile: slope-lower / slope-middle /
/// slope-upper between 10 % and 90 % of the heap height. Empty for an unknown kind.
std::vector<CurveSegment> defaultSegments(const Curve& curve);

}  // namespace dem::gap
