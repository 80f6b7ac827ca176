// Minimal CSV reader: enough for design tables written by spreadsheets and by Design::toCsv().
#include "csv_reader.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace dem::calib::detail {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::expected<std::vector<std::string>, std::string> splitLine(const std::string& line, std::size_t lineNo) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(trim(field));
      field.clear();
    } else {
      field += c;
    }
  }
  if (quoted) return std::unexpected(fmt::format("CSV line {}: unterminated quote", lineNo));
  fields.push_back(trim(field));
  return fields;
}

}  // namespace

std::expected<CsvTable, std::string> parseCsv(const std::string& text) {
  CsvTable table;
  bool haveHeader = false;
  std::size_t lineNo = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    auto end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++lineNo;
    if (trim(line).empty()) {
      if (end == text.size()) break;
      continue;
    }
    auto fields = splitLine(line, lineNo);
    if (!fields) return std::unexpected(fields.error());
    if (!haveHeader) {
      table.header = std::move(*fields);
      haveHeader = true;
    } else {
      table.rows.push_back(std::move(*fields));
    }
    if (end == text.size()) break;
  }
  if (!haveHeader) return std::unexpected(std::string("CSV: no header line"));
  return table;
}

std::optional<double> parseNumber(const std::string& field) {
  if (field.empty()) return std::nullopt;
  const char* begin = field.data();
  const char* end = field.data() + field.size();
  if (*begin == '+') ++begin;  // from_chars rejects a leading '+'
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace dem::calib::detail
