#include "offline/common/csv_rows.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace acas::offline {
namespace {

bool parse_float(const std::string& field, float* out) {
  const char* begin = field.c_str();
  while (*begin == ' ' || *begin == '\t') {
    ++begin;
  }
  char* end = nullptr;
  errno = 0;
  const float value = std::strtof(begin, &end);
  while (end != nullptr && (*end == ' ' || *end == '\t' || *end == '\r')) {
    ++end;
  }
  if (end == begin || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    return false;
  }
  *out = value;
  return true;
}

}  // namespace

CsvRows read_csv_rows(const std::filesystem::path& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot open " + path.string());
  }
  CsvRows rows;
  rows.columns = columns;
  std::string line;
  std::size_t line_no = 0;
  bool first_data_line = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') {
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) {
      fields.push_back(field);
    }
    std::vector<float> parsed(fields.size());
    bool numeric = true;
    std::size_t bad = 0;
    for (std::size_t i = 0; i < fields.size() && numeric; ++i) {
      numeric = parse_float(fields[i], &parsed[i]);
      bad = i;
    }
    if (!numeric && first_data_line) {
      first_data_line = false;  // a header line
      continue;
    }
    first_data_line = false;
    const std::string where = path.string() + ":" + std::to_string(line_no);
    if (!numeric) {
      throw std::runtime_error(where + ": column " + std::to_string(bad + 1) + " '" + fields[bad] +
                               "' is not a number");
    }
    if (fields.size() != columns) {
      throw std::runtime_error(where + ": " + std::to_string(fields.size()) + " values, expected " +
                               std::to_string(columns) + " (one per network input)");
    }
    rows.values.insert(rows.values.end(), parsed.begin(), parsed.end());
  }
  if (rows.values.empty()) {
    throw std::runtime_error(path.string() + ": no rows of numbers");
  }
  return rows;
}

}  // namespace acas::offline
