// timeseries.csv: one row per output interval (run/protocol_types.hpp Row), comma separated, with
// a header line of column names. docs/run.md describes the columns. Numbers have 10 significant
// digits (integers exactly); the writer counts the bytes it wrote, so that a checkpoint can
// record the file's length and a resumed run can cut the file back to it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "run/protocol_types.hpp"

namespace flowarrest {

// A column of the time series (the table in timeseries.cpp is the single source of the header,
// the rows and `flowarrest columns`).
struct TimeSeriesColumn {
  const char* name;
  const char* unit;
  bool integer;  // written exactly (counts, steps)
  const char* description;
};
const std::vector<TimeSeriesColumn>& timeseries_column_table();
// Column names in file order.
const std::vector<std::string>& timeseries_columns();
// One line (with its newline).
std::string format_row(const Row& row);

class TimeSeriesWriter {
 public:
  // A new file with the header line; throws std::runtime_error if it cannot be written.
  static TimeSeriesWriter create(const std::string& path);
  // An existing file cut back to `bytes` (its length at a checkpoint) for appending. Throws
  // InputError if the file is missing, shorter than that, or its header is not this version's.
  static TimeSeriesWriter resume(const std::string& path, std::uint64_t bytes);
  TimeSeriesWriter(TimeSeriesWriter&& other) noexcept;
  TimeSeriesWriter& operator=(TimeSeriesWriter&&) = delete;
  ~TimeSeriesWriter();

  void append(const Row& row);
  // Flushes to the operating system and to disk (fsync), e.g. before a checkpoint.
  void sync();
  std::uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

 private:
  TimeSeriesWriter(std::string path, std::FILE* file, std::uint64_t bytes);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t bytes_ = 0;
};

struct TimeSeries {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // rows[k][column]
  // Throws std::out_of_range naming the column if there is none.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
};

// Throws InputError naming the file and line for a malformed file.
TimeSeries read_timeseries(const std::string& path);

}  // namespace flowarrest
