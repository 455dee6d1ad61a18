#include "pointguard/app/record/log_row.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unordered_set>

namespace pointguard::app {
namespace {
bool NeedsQuoting(std::string_view text) {
  return text.find_first_of(",\"\r\n") != std::string_view::npos;
}
}  // namespace

LogSchema::LogSchema(std::vector<std::string> columns) : columns_(std::move(columns)) {
  std::unordered_set<std::string_view> seen;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const std::string& name = columns_[i];
    if (name.empty()) {
      throw std::invalid_argument("log schema: column " + std::to_string(i) + " has an empty name");
    }
    if (NeedsQuoting(name)) {
      throw std::invalid_argument("log schema: column " + std::to_string(i) + " '" + name +
                                  "' contains a comma, quote or line break");
    }
    if (!seen.insert(name).second) {
      throw std::invalid_argument("log schema: column '" + name + "' appears twice");
    }
  }
}

std::optional<std::size_t> LogSchema::Find(std::string_view name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - columns_.begin());
}

std::size_t LogSchema::Index(std::string_view name) const {
  if (const auto index = Find(name)) return *index;
  throw std::out_of_range("log schema: no column '" + std::string(name) + "'");
}

LogRow::LogRow(std::size_t columns) : cells_(columns) {}

LogRow::Cell* LogRow::At(std::size_t column) {
  if (column >= cells_.size()) {
    truncated_ = true;
    return nullptr;
  }
  return &cells_[column];
}

void LogRow::Set(std::size_t column, double value) {
  if (Cell* cell = At(column)) {
    cell->kind = Kind::kReal;
    cell->real_value = value;
  }
}

void LogRow::SetInt(std::size_t column, std::int64_t value) {
  if (Cell* cell = At(column)) {
    cell->kind = Kind::kInt;
    cell->int_value = value;
  }
}

void LogRow::Set(std::size_t column, std::string_view text) {
  if (Cell* cell = At(column)) {
    if (text.size() > kMaxText) truncated_ = true;
    const std::size_t size = std::min(text.size(), kMaxText);
    std::memcpy(cell->text.data(), text.data(), size);
    cell->text_size = static_cast<std::uint8_t>(size);
    cell->kind = Kind::kText;
  }
}

void LogRow::Clear() {
  for (Cell& cell : cells_) cell.kind = Kind::kEmpty;
  truncated_ = false;
}

std::size_t FormatExactDouble(double value, char* out) {
  if (std::isnan(value)) {
    std::memcpy(out, "nan", 3);
    return 3;
  }
  // Shortest round-trip form; "inf" and "-inf" for infinities, as from_chars reads back.
  const auto result = std::to_chars(out, out + 32, value);
  return static_cast<std::size_t>(result.ptr - out);
}

std::size_t LogRow::FormatCsv(char* out) const {
  char* p = out;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (i > 0) *p++ = ',';
    const Cell& cell = cells_[i];
    switch (cell.kind) {
      case Kind::kEmpty:
        break;
      case Kind::kInt:
        p = std::to_chars(p, p + 24, cell.int_value).ptr;
        break;
      case Kind::kReal:
        p += FormatExactDouble(cell.real_value, p);
        break;
      case Kind::kText: {
        const std::string_view text(cell.text.data(), cell.text_size);
        if (!NeedsQuoting(text)) {
          std::memcpy(p, text.data(), text.size());
          p += text.size();
          break;
        }
        *p++ = '"';
        for (const char c : text) {
          if (c == '"') *p++ = '"';
          *p++ = c;
        }
        *p++ = '"';
        break;
      }
    }
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - out);
}

}  // namespace pointguard::app
