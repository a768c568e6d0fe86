#pragma once
// A small CSV reader for numeric tables with a header row: plain commas, no
// quoting (session files are numbers only). Remembers line numbers so errors
// can name file, line and column.
#include <cstdio>
#include <string>
#include <vector>

namespace deixis::cli {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;  ///< 1-based line of each row in the file
};

inline std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

/// Reads `path` ("-" for standard input). Blank lines are skipped; every row
/// must have as many cells as the header.
inline bool read_csv_table(const std::string& path, CsvTable& table, std::string& error) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = path + ": cannot open for reading";
    return false;
  }
  std::string line;
  int line_number = 0;
  bool ok = true;
  int c;
  const auto finish_line = [&]() {
    ++line_number;
    if (!ok) return;
    if (trim(line).empty()) return;
    auto cells = split_csv_line(line);
    if (table.header.empty()) {
      table.header = std::move(cells);
    } else if (cells.size() != table.header.size()) {
      error = path + ":" + std::to_string(line_number) + ": " + std::to_string(cells.size()) + " cells, the header has " +
              std::to_string(table.header.size());
      ok = false;
    } else {
      table.rows.push_back(std::move(cells));
      table.line_numbers.push_back(line_number);
    }
  };
  while ((c = std::fgetc(f)) != EOF) {
    if (c == '\n') {
      finish_line();
      line.clear();
    } else {
      line.push_back(static_cast<char>(c));
      if (line.size() > (1u << 20)) {
        error = path + ":" + std::to_string(line_number + 1) + ": line longer than 1 MiB";
        ok = false;
        break;
      }
    }
  }
  if (ok && !line.empty()) finish_line();
  if (f != stdin) std::fclose(f);
  if (ok && table.header.empty()) {
    error = path + ": empty file (no header row)";
    ok = false;
  }
  return ok;
}

}  // namespace deixis::cli
