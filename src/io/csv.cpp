#include "visnav/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "visnav/core/error.hpp"
#include "visnav/io/json_io.hpp"

namespace visnav::io {

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  // Shortest representation that parses back to exactly the same double.
  const auto res = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, res.ptr);
}

double parse_double(const std::string& text) {
  if (text.empty() || text == "nan" || text == "NaN" || text == "-nan") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (text == "inf" || text == "+inf") return std::numeric_limits<double>::infinity();
  if (text == "-inf") return -std::numeric_limits<double>::infinity();
  double v = 0.0;
  const char* begin = text.data() + (text[0] == '+' ? 1 : 0);
  const auto res = std::from_chars(begin, text.data() + text.size(), v);
  require(res.ec == std::errc() && res.ptr == text.data() + text.size(), "'{}' is not a number",
          text);
  return v;
}

std::string csv_escape(const std::string& field) {
  if (field.find_first_of(",\"\r\n") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> header)
    : path_(path), header_(std::move(header)) {
  require(!header_.empty(), "CsvWriter: '{}' needs at least one column", path_);
  out_.open(path_, std::ios::binary | std::ios::trunc);
  if (!out_) fail("CsvWriter: cannot open '{}' for writing: {}", path_, std::strerror(errno));
  std::string line;
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (i) line += ',';
    line += csv_escape(header_[i]);
  }
  write_line(line);
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw.
  }
}

void CsvWriter::write_line(const std::string& line) {
  require(out_.is_open(), "CsvWriter: '{}' is closed", path_);
  out_ << line << '\n';
  if (!out_) fail("CsvWriter: write to '{}' failed", path_);
}

void CsvWriter::row(const std::vector<double>& values) {
  require(values.size() == header_.size(), "CsvWriter: row {} of '{}' has {} values, header has {}",
          rows_ + 1, path_, values.size(), header_.size());
  line_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    line_ += format_double(values[i]);
  }
  write_line(line_);
  ++rows_;
}

void CsvWriter::row(const std::vector<CsvCell>& cells) {
  require(cells.size() == header_.size(), "CsvWriter: row {} of '{}' has {} cells, header has {}",
          rows_ + 1, path_, cells.size(), header_.size());
  line_.clear();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line_ += ',';
    if (const auto* d = std::get_if<double>(&cells[i])) {
      line_ += format_double(*d);
    } else if (const auto* n = std::get_if<std::int64_t>(&cells[i])) {
      line_ += std::to_string(*n);
    } else {
      line_ += csv_escape(std::get<std::string>(cells[i]));
    }
  }
  write_line(line_);
  ++rows_;
}

void CsvWriter::flush() {
  if (out_.is_open()) out_.flush();
}

void CsvWriter::close() {
  if (!out_.is_open()) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  require(ok, "CsvWriter: writing '{}' failed", path_);
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  fail("CSV has no column '{}'", name);
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(parse_double(r[c]));
  return out;
}

CsvTable read_csv(const std::string& path) {
  const std::string text = read_file_bytes(path);
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, field_started = false;
  auto end_record = [&] {
    record.push_back(std::move(field));
    field.clear();
    records.push_back(std::move(record));
    record.clear();
    field_started = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"' && field.empty()) {
      quoted = true;
      field_started = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      field_started = true;
    } else if (c == '\n') {
      end_record();
    } else if (c != '\r') {
      field += c;
      field_started = true;
    }
  }
  require(!quoted, "'{}': unterminated quoted field", path);
  if (field_started || !record.empty()) end_record();
  require(!records.empty(), "'{}' is empty (no header line)", path);
  CsvTable table;
  table.header = std::move(records[0]);
  for (std::size_t r = 1; r < records.size(); ++r) {
    require(records[r].size() == table.header.size(), "'{}' line {}: {} fields, header has {}",
            path, r + 1, records[r].size(), table.header.size());
    table.rows.push_back(std::move(records[r]));
  }
  return table;
}

}  // namespace visnav::io
