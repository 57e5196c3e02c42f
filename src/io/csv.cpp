#include "horizon/csv.hpp"

#include "horizon/types.hpp"

#include <algorithm>
#include <fstream>

namespace horizon {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  // Spaces around a cell (", gx_rad_s") and a CR before the newline are not part of it.
  auto finish = [&] {
    while (!cur.empty() && (cur.back() == '\r' || cur.back() == ' ' || cur.back() == '\t')) cur.pop_back();
    size_t lead = 0;
    while (lead < cur.size() && (cur[lead] == ' ' || cur[lead] == '\t')) ++lead;
    out.push_back(cur.substr(lead));
    cur.clear();
  };
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (ch == '"') {
      if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else
        quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      finish();
    } else {
      cur += ch;
    }
  }
  finish();
  return out;
}

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return int(i);
  return -1;
}

const std::string& CsvTable::cell(size_t row, int c) const {
  static const std::string empty;
  if (c < 0 || row >= rows.size() || size_t(c) >= rows[row].size()) return empty;
  return rows[row][size_t(c)];
}

double CsvTable::number(size_t row, int c, double fallback) const {
  const std::string& v = cell(row, c);
  if (v.empty()) return fallback;
  try {
    size_t used = 0;
    const double x = std::stod(v, &used);
    if (used == v.size()) return x;
  } catch (const std::exception&) {}
  throw Error(path + ": line " + std::to_string(line[row]) + ", column " + header[size_t(c)] + ": '" + v +
              "' is not a number");
}

std::string CsvTable::raw(size_t row) const {
  std::string s;
  for (size_t i = 0; i < rows[row].size(); ++i) s += (i ? "," : "") + rows[row][i];
  return s;
}

CsvTable read_csv(const std::string& path, const std::string& what) {
  std::ifstream f(path);
  if (!f) throw Error(path + ": cannot open the " + what);
  CsvTable t;
  t.path = path;
  std::string line;
  if (!std::getline(f, line)) throw Error(path + ": empty " + what);
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
  t.header = split_csv_line(line);
  int n = 1;
  while (std::getline(f, line)) {
    const int first = ++n;
    if (line.empty() || line == "\r") continue;
    // A quoted cell may hold newlines (RFC 4180): an odd count of quotes means it goes on.
    std::string next;
    while (std::count(line.begin(), line.end(), '"') % 2 == 1 && std::getline(f, next)) {
      line += '\n' + next;
      ++n;
    }
    t.rows.push_back(split_csv_line(line));
    t.line.push_back(first);
  }
  return t;
}

}  // namespace horizon
