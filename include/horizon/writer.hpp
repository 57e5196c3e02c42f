// Per-frame writers: the CSV / JSONL table whose first columns are the contract
//   source,frame,has_horizon,x1,y1,x2,y2,roll_deg,pitch_deg,confidence,ms
// (README "The per-frame contract"); more columns may follow.
#pragma once

#include "horizon/frame_source.hpp"
#include "horizon/pipeline.hpp"

#include <fstream>
#include <string>
#include <vector>

namespace horizon {

// The per-frame table: the contract's columns first, more may follow.
// source,frame,has_horizon,x1,y1,x2,y2,roll_deg,pitch_deg,confidence,ms
const std::vector<std::string>& contract_columns();

class RowWriter {
 public:
  // path: *.csv, *.jsonl (any case), "-" (CSV on stdout) or an existing device or FIFO (CSV:
  // /dev/null); stdout, devices and FIFOs are flushed row by row, so that a pipe gets each row
  // as it is written. Throws horizon::Error for another extension or when it cannot write.
  RowWriter(const std::string& path, std::vector<std::string> columns);
  ~RowWriter();  // flushes; a failure there is only printed, so flush() first to handle it
  // One value per column ("" = empty/null). Every write and flush is checked: a failed one (a
  // full disk, a closed pipe) throws horizon::Error naming the output, and nothing more is written.
  void write(const std::vector<std::string>& values);
  void flush();

 private:
  void check();  // throws when the stream has failed
  std::vector<std::string> columns_;
  std::string path_;
  std::ofstream file_;
  std::ostream* out_ = nullptr;
  bool jsonl_ = false;
  bool flush_rows_ = false;
};

// The contract's values for one frame (empty fields where they do not apply).
std::vector<std::string> contract_values(const Frame& frame, const FrameResult* result);
std::string format_number(double v, int decimals);

}  // namespace horizon
