#pragma once
// A tiny CSV writer (RFC 4180 quoting) for run logs, and a reader for tests and tools. Doubles are
// written in the shortest form that reads back to the same value; non-finite values are written
// as "nan", "inf", "-inf".
#include <cstdint>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

namespace visnav::io {

using CsvCell = std::variant<double, std::int64_t, std::string>;

/// Shortest round-trip text of a double ("nan", "inf", "-inf" for non-finite values).
std::string format_double(double value);

/// Parses what format_double writes (and any other decimal / scientific number); visnav::Error
/// naming the text otherwise. Empty text reads as NaN.
double parse_double(const std::string& text);

class CsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header. visnav::Error if it cannot be opened or
  /// the header is empty. Rows stream straight to the file so a crashed run still has its log.
  CsvWriter(const std::string& path, std::vector<std::string> header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// One row; visnav::Error if its length differs from the header's.
  void row(const std::vector<double>& values);
  void row(const std::vector<CsvCell>& cells);
  void flush();
  /// Flushes and closes; visnav::Error if writing failed. Idempotent.
  void close();

  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows_written() const { return rows_; }
  const std::string& path() const { return path_; }

 private:
  void write_line(const std::string& line);

  std::string path_;
  std::vector<std::string> header_;
  std::ofstream out_;
  std::size_t rows_ = 0;
  std::string line_;  // reused
};

/// Quotes a field if it holds a comma, quote, CR or LF.
std::string csv_escape(const std::string& field);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of a header column; visnav::Error naming it if absent.
  std::size_t column(const std::string& name) const;
  /// A column parsed as doubles.
  std::vector<double> numbers(const std::string& name) const;
};

/// Reads a CSV file with a header line (RFC 4180 quoting). visnav::Error for a missing file or a
/// row whose length differs from the header's.
CsvTable read_csv(const std::string& path);

}  // namespace visnav::io
