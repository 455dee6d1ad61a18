#pragma once
// Writers of log.csv: a header line of column names, then one line per committed row.
//
//   CsvLogWriter log("out/log.csv", LogSchema({"t_ns", "tick", "d_m"}));
//   const std::size_t d_m = log.schema().Index("d_m");     // look up once, at set-up
//   if (LogRow* row = log.BeginRow()) {                     // every tick
//     row->Set(0, t_ns); row->Set(1, tick); row->Set(d_m, d);
//     log.CommitRow();
//   }
//   log.Close();                                            // on stop; the destructor too
//
// CsvLogWriter formats and buffers in the calling thread and writes a block when the buffer
// fills: the writer of lockstep runs. ThreadedCsvLogWriter is the real-time variant: the
// control thread fills preallocated rows and hands them over through a lock-free queue; a
// writer thread formats and writes them, so the control thread never does file I/O, never
// allocates and never blocks. Neither throws from BeginRow/CommitRow: an I/O error is kept
// and thrown by Close().
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pointguard/app/record/log_row.h"

namespace pointguard::app {

class LogWriter {
 public:
  virtual ~LogWriter() = default;
  virtual const LogSchema& schema() const = 0;
  // The cleared row for the next line, or nullptr when none is free (the threaded writer's
  // queue is full): the caller skips this row, which is counted in rows_dropped().
  virtual LogRow* BeginRow() = 0;
  // Commits the row returned by the last BeginRow().
  virtual void CommitRow() = 0;
  // Writes everything committed, closes the file; idempotent. Throws std::runtime_error
  // naming the file when any write failed.
  virtual void Close() = 0;
  virtual std::int64_t rows_committed() const = 0;
  virtual std::int64_t rows_dropped() const = 0;
  // Rows in which a text was cut or a column index was out of range.
  virtual std::int64_t rows_truncated() const = 0;
};

// Buffered CSV output to a file; the building block of both writers.
class CsvFile {
 public:
  // Creates or truncates `path` and writes the header. Throws std::runtime_error naming the
  // path when it cannot be opened.
  CsvFile(const std::string& path, const LogSchema& schema, std::size_t buffer_bytes = 1 << 18);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  void Append(const LogRow& row);  // never throws; a failed write is kept for Close()
  void Flush();
  void Close();                    // idempotent; throws on any earlier failed write
  const std::string& path() const { return path_; }

 private:
  void WriteBuffer();

  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::size_t max_line_ = 0;
  std::string error_;  // first write error, empty when none
};

class CsvLogWriter final : public LogWriter {
 public:
  CsvLogWriter(const std::string& path, LogSchema schema);
  ~CsvLogWriter() override;

  const LogSchema& schema() const override { return schema_; }
  LogRow* BeginRow() override;
  void CommitRow() override;
  void Close() override;
  // Writes the buffered rows to the file now (e.g. every second of a long lockstep run).
  void Flush() { file_.Flush(); }
  std::int64_t rows_committed() const override { return committed_; }
  std::int64_t rows_dropped() const override { return 0; }
  std::int64_t rows_truncated() const override { return truncated_; }

 private:
  LogSchema schema_;
  CsvFile file_;
  LogRow row_;
  std::int64_t committed_ = 0;
  std::int64_t truncated_ = 0;
};

class ThreadedCsvLogWriter final : public LogWriter {
 public:
  // `capacity_rows` rows are preallocated (40 s at 200 Hz by default): the writer thread
  // can stall that long (slow disk) before rows are dropped. Starts the writer thread.
  ThreadedCsvLogWriter(const std::string& path, LogSchema schema,
                       std::size_t capacity_rows = 8192);
  ~ThreadedCsvLogWriter() override;

  const LogSchema& schema() const override;
  LogRow* BeginRow() override;  // wait-free
  void CommitRow() override;    // wait-free
  void Close() override;        // drains the queue, joins the thread, closes the file
  std::int64_t rows_committed() const override;
  std::int64_t rows_dropped() const override;
  std::int64_t rows_truncated() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pointguard::app
