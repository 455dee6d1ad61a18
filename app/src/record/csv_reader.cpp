#include "pointguard/app/record/csv_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <unordered_set>

namespace pointguard::app {

std::optional<std::size_t> LogTable::Find(std::string_view name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - columns_.begin());
}

std::size_t LogTable::Index(std::string_view name) const {
  if (const auto index = Find(name)) return *index;
  std::string known;
  for (const auto& column : columns_) known += (known.empty() ? "" : ", ") + column;
  throw std::runtime_error(source_ + ": no column '" + std::string(name) + "' (columns: " +
                           known + ")");
}

namespace {
// Line numbers in messages are 1-based file lines: the header is line 1.
std::string Where(const std::string& source, std::size_t row, std::string_view column) {
  return source + ": line " + std::to_string(row + 2) + ", column '" + std::string(column) + "'";
}
}  // namespace

std::vector<double> LogTable::Doubles(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<double> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) {
    const std::string_view cell = Cell(r, column);
    if (cell.empty()) {
      values[r] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const auto value = ParseExactDouble(cell);
    if (!value) throw std::runtime_error(Where(source_, r, name) + ": '" + std::string(cell) + "' is not a number");
    values[r] = *value;
  }
  return values;
}

std::vector<std::int64_t> LogTable::Int64s(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<std::int64_t> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) {
    const auto value = ParseInt64(Cell(r, column));
    if (!value) {
      throw std::runtime_error(Where(source_, r, name) + ": '" + std::string(Cell(r, column)) +
                               "' is not an integer");
    }
    values[r] = *value;
  }
  return values;
}

std::vector<std::string> LogTable::Texts(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<std::string> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) values[r] = std::string(Cell(r, column));
  return values;
}

std::optional<double> ParseExactDouble(std::string_view text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ParseInt64(std::string_view text) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

LogTable ParseCsvLog(std::string_view text, std::string source) {
  return LogTable::FromText(std::vector<char>(text.begin(), text.end()), std::move(source));
}

LogTable LogTable::FromText(std::vector<char> text_in, std::string source) {
  LogTable table;
  table.source_ = std::move(source);
  table.text_ = std::move(text_in);
  const std::string_view text(table.text_.data(), table.text_.size());
  std::vector<std::string_view> fields;
  // The field being read: text[begin, end) while it is a plain run of the file, else `owned`
  // (after a quote or a stray CR), built as the characters are read.
  std::size_t begin = 0, end = 0;
  bool contiguous = true;
  std::string owned;
  std::size_t line = 1;        // current physical line, for messages
  std::size_t record_line = 1;  // line where the current record started
  bool in_quotes = false;
  bool at_record_start = true;
  bool header_done = false;

  const auto start_field = [&](std::size_t at) {
    begin = end = at;
    contiguous = true;
    owned.clear();
  };
  const auto go_owned = [&] {
    if (contiguous) owned.assign(text.substr(begin, end - begin));
    contiguous = false;
  };
  const auto end_field = [&] {
    if (contiguous) {
      fields.push_back(text.substr(begin, end - begin));
    } else {
      fields.push_back(table.unescaped_.emplace_back(std::move(owned)));
      owned.clear();
    }
  };
  const auto end_record = [&] {
    end_field();
    if (!header_done) {
      header_done = true;
      std::unordered_set<std::string_view> seen;
      for (const std::string_view name : fields) {
        if (name.empty() || !seen.insert(name).second) {
          throw std::runtime_error(table.source_ + ": line 1: column name '" + std::string(name) +
                                   "' is empty or appears twice");
        }
        table.columns_.emplace_back(name);
      }
      // About one cell per 12 characters of a numeric log: one allocation instead of ~20.
      table.cells_.reserve(text.size() / 12);
    } else {
      if (fields.size() != table.columns_.size()) {
        throw std::runtime_error(table.source_ + ": line " + std::to_string(record_line) + ": " +
                                 std::to_string(fields.size()) + " fields, the header has " +
                                 std::to_string(table.columns_.size()));
      }
      table.cells_.insert(table.cells_.end(), fields.begin(), fields.end());
    }
    fields.clear();
    at_record_start = true;
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (at_record_start) {
      record_line = line;
      at_record_start = false;
      start_field(i);
    }
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          owned += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        owned += c;
      }
      continue;
    }
    switch (c) {
      case '"':
        go_owned();
        in_quotes = true;
        break;
      case ',':
        end_field();
        start_field(i + 1);
        break;
      case '\r':
        // CRLF line ends; a CR anywhere else is dropped from the cell, as before.
        if (!(i + 1 == text.size() || text[i + 1] == '\n')) go_owned();
        break;
      case '\n':
        end_record();
        ++line;
        break;
      default: {
        // A run of plain characters at once: the log's cells are all plain numbers.
        std::size_t j = i + 1;
        while (j < text.size() && text[j] != ',' && text[j] != '\n' && text[j] != '\r' && text[j] != '"') ++j;
        if (contiguous && end == i) {
          end = j;
        } else {
          go_owned();
          owned.append(text.data() + i, j - i);
        }
        i = j - 1;
      }
    }
  }
  if (in_quotes) {
    throw std::runtime_error(table.source_ + ": line " + std::to_string(record_line) +
                             ": a quoted field is not closed");
  }
  if (!at_record_start) end_record();  // last line without '\n'
  if (!header_done) throw std::runtime_error(table.source_ + ": empty file, expected a header line");
  return table;
}

LogTable ReadCsvLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::vector<char> content;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0) {
    content.resize(static_cast<std::size_t>(size));
    in.read(content.data(), size);
  }
  if (in.bad() || (size > 0 && in.gcount() != size)) throw std::runtime_error(path + ": read failed");
  return LogTable::FromText(std::move(content), path);
}

}  // namespace pointguard::app
