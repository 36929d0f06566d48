// Rows of numbers from a CSV file: the format `acas blob run` and `acas export --calibration`
// read. Blank lines and lines starting with '#' are skipped; a first line that is not numeric is
// taken as a header and skipped too.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

namespace acas::offline {

struct CsvRows {
  std::size_t columns = 0;
  std::vector<float> values;  // row-major, rows() x columns
  std::size_t rows() const { return columns == 0 ? 0 : values.size() / columns; }
};

// Every row must have `columns` values; otherwise an exception names the file, line and column.
CsvRows read_csv_rows(const std::filesystem::path& path, std::size_t columns);

}  // namespace acas::offline
