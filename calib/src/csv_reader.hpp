#pragma once
// Minimal CSV reader for design tables (internal to calib/).
#include <expected>
#include <optional>
#include <string>
#include <vector>

namespace dem::calib::detail {

/// Header and rows of raw string fields.
struct CsvTable {
  std::vector<std::string> header;             ///< first non-empty line, trimmed fields
  std::vector<std::vector<std::string>> rows;  ///< remaining non-empty lines
};

/// Splits CSV text (comma separated, optional double quotes, CRLF tolerated, blank lines skipped).
std::expected<CsvTable, std::string> parseCsv(const std::string& text);
/// Parses a whole trimmed field as a finite double (std::from_chars), or nullopt.
std::optional<double> parseNumber(const std::string& field);

}  // namespace dem::calib::detail
