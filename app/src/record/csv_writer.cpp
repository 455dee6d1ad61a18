#include "pointguard/app/record/csv_writer.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "pointguard/app/runtime/spsc_queue.h"

namespace pointguard::app {

CsvFile::CsvFile(const std::string& path, const LogSchema& schema, std::size_t buffer_bytes)
    : path_(path), file_(std::fopen(path.c_str(), "wb")) {
  if (file_ == nullptr) {
    throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  }
  max_line_ = LogRow(schema.size()).MaxLineChars();
  buffer_.resize(std::max(buffer_bytes, 2 * max_line_));
  std::string header;
  for (std::size_t i = 0; i < schema.size(); ++i) {
    if (i > 0) header += ',';
    header += schema.name(i);
  }
  header += '\n';
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) {
    error_ = std::strerror(errno);
  }
}

CsvFile::~CsvFile() {
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pointguard: %s\n", e.what());  // destructors must not throw
  }
}

void CsvFile::Append(const LogRow& row) {
  if (file_ == nullptr) return;
  if (buffer_.size() - used_ < max_line_) WriteBuffer();
  used_ += row.FormatCsv(buffer_.data() + used_);
}

void CsvFile::WriteBuffer() {
  if (used_ > 0 && std::fwrite(buffer_.data(), 1, used_, file_) != used_ && error_.empty()) {
    error_ = std::strerror(errno);
  }
  used_ = 0;
}

void CsvFile::Flush() {
  if (file_ == nullptr) return;
  WriteBuffer();
  if (std::fflush(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
}

void CsvFile::Close() {
  if (file_ != nullptr) {
    Flush();
    if (std::fclose(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
    file_ = nullptr;
  }
  if (!error_.empty()) {
    const std::string error = path_ + ": write failed: " + error_;
    error_.clear();  // reported once
    throw std::runtime_error(error);
  }
}

// ---------------------------------------------------------------------------------------

CsvLogWriter::CsvLogWriter(const std::string& path, LogSchema schema)
    : schema_(std::move(schema)), file_(path, schema_), row_(schema_.size()) {}

CsvLogWriter::~CsvLogWriter() = default;  // CsvFile's destructor flushes

LogRow* CsvLogWriter::BeginRow() {
  row_.Clear();
  return &row_;
}

void CsvLogWriter::CommitRow() {
  if (row_.truncated()) ++truncated_;
  file_.Append(row_);
  ++committed_;
}

void CsvLogWriter::Close() { file_.Close(); }

// ---------------------------------------------------------------------------------------

// Rows live in a preallocated pool; their indices circulate through two SPSC queues:
// `free` (writer thread -> control thread) and `filled` (control thread -> writer thread).
// Each queue holds every index, so a push never fails and nothing is ever allocated.
struct ThreadedCsvLogWriter::Impl {
  Impl(const std::string& path, LogSchema log_schema, std::size_t capacity)
      : schema(std::move(log_schema)),
        file(path, schema),
        rows(capacity, LogRow(schema.size())),
        free_rows(capacity),
        filled_rows(capacity) {
    for (std::uint32_t i = 0; i < capacity; ++i) free_rows.TryPush(i);
    writer = std::thread([this] { Drain(); });
  }

  void Drain() {
    using std::chrono::steady_clock;
    auto last_flush = steady_clock::now();
    for (;;) {
      // Read the flag before draining: rows committed before Close() set it are all seen.
      const bool closing = stopping.load(std::memory_order_acquire);
      std::uint32_t index = 0;
      bool wrote = false;
      while (filled_rows.TryPop(&index)) {
        file.Append(rows[index]);
        free_rows.TryPush(index);
        wrote = true;
      }
      if (closing) return;
      // A crash loses at most about a second of rows.
      if (wrote && steady_clock::now() - last_flush > std::chrono::seconds(1)) {
        file.Flush();
        last_flush = steady_clock::now();
      }
      if (!wrote) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  LogSchema schema;
  CsvFile file;
  std::vector<LogRow> rows;
  SpscQueue<std::uint32_t> free_rows;
  SpscQueue<std::uint32_t> filled_rows;
  std::atomic<bool> stopping{false};
  std::thread writer;
  // Touched by the control thread only:
  bool holding = false;
  std::uint32_t current = 0;
  // Written by the control thread, read by anyone:
  std::atomic<std::int64_t> committed{0};
  std::atomic<std::int64_t> dropped{0};
  std::atomic<std::int64_t> truncated{0};
};

ThreadedCsvLogWriter::ThreadedCsvLogWriter(const std::string& path, LogSchema schema,
                                           std::size_t capacity_rows) {
  if (capacity_rows == 0 || capacity_rows > (1u << 24)) {
    throw std::invalid_argument(path + ": ThreadedCsvLogWriter capacity_rows: " +
                                std::to_string(capacity_rows) + " is outside [1, 16777216]");
  }
  impl_ = std::make_unique<Impl>(path, std::move(schema), capacity_rows);
}

ThreadedCsvLogWriter::~ThreadedCsvLogWriter() {
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pointguard: %s\n", e.what());
  }
}

const LogSchema& ThreadedCsvLogWriter::schema() const { return impl_->schema; }

LogRow* ThreadedCsvLogWriter::BeginRow() {
  Impl& impl = *impl_;
  if (!impl.holding) {
    if (!impl.free_rows.TryPop(&impl.current)) {
      impl.dropped.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    impl.holding = true;
  }
  LogRow& row = impl.rows[impl.current];
  row.Clear();
  return &row;
}

void ThreadedCsvLogWriter::CommitRow() {
  Impl& impl = *impl_;
  if (!impl.holding) return;  // BeginRow() returned nullptr: nothing to commit
  if (impl.rows[impl.current].truncated()) impl.truncated.fetch_add(1, std::memory_order_relaxed);
  impl.filled_rows.TryPush(impl.current);
  impl.holding = false;
  impl.committed.fetch_add(1, std::memory_order_relaxed);
}

void ThreadedCsvLogWriter::Close() {
  Impl& impl = *impl_;
  if (impl.writer.joinable()) {
    impl.stopping.store(true, std::memory_order_release);
    impl.writer.join();
  }
  impl.file.Close();
}

std::int64_t ThreadedCsvLogWriter::rows_committed() const { return impl_->committed.load(); }
std::int64_t ThreadedCsvLogWriter::rows_dropped() const { return impl_->dropped.load(); }
std::int64_t ThreadedCsvLogWriter::rows_truncated() const { return impl_->truncated.load(); }

}  // namespace pointguard::app
