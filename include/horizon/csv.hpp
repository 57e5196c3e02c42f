// One CSV reader for every table the project reads (labels, truth, IMU logs, detect output,
// heading batches): a header line, then rows; quoted fields, CR and trailing blanks handled,
// blank lines skipped.
#pragma once

#include <string>
#include <vector>

namespace horizon {

std::vector<std::string> split_csv_line(const std::string& line);

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line;                      // the file's line number (header = 1) of each row, for error messages
  int column(const std::string& name) const;  // −1 when absent
  const std::string& cell(size_t row, int column) const;  // "" when absent or short
  // The cell as a number: `fallback` when it is empty or absent; text that is not a number
  // throws horizon::Error naming the file, the line and the column.
  double number(size_t row, int column, double fallback) const;
  std::string raw(size_t row) const;  // the row joined back, for messages
};

// Throws horizon::Error "<path>: cannot open the <what>" / "<path>: empty <what>".
CsvTable read_csv(const std::string& path, const std::string& what);

}  // namespace horizon
