#include "horizon/writer.hpp"
#include "horizon/frame_source.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

namespace horizon {

const std::vector<std::string>& contract_columns() {
  static const std::vector<std::string> c{"source", "frame",    "has_horizon", "x1",         "y1", "x2",
                                          "y2",     "roll_deg", "pitch_deg",   "confidence", "ms"};
  return c;
}

std::string format_number(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // no "-0.000"
    bool zero = true;
    for (char c : s)
      if (c >= '1' && c <= '9') zero = false;
    if (zero) s.erase(0, 1);
  }
  return s;
}

std::vector<std::string> contract_values(const Frame& f, const FrameResult* r) {
  std::vector<std::string> v{f.source, std::to_string(f.index)};
  if (!r) {  // the frame could not be read: nothing is known
    v.insert(v.end(), 9, "");
    return v;
  }
  const bool has = r->detection.has_horizon && r->has_attitude;
  v.push_back(has ? "1" : "0");
  if (has) {
    v.push_back(format_number(r->p1.x, 2));
    v.push_back(format_number(r->p1.y, 2));
    v.push_back(format_number(r->p2.x, 2));
    v.push_back(format_number(r->p2.y, 2));
    v.push_back(format_number(r->attitude.roll_deg, 3));
    v.push_back(format_number(r->attitude.pitch_deg, 3));
    v.push_back(format_number(r->detection.confidence, 3));
  } else {
    v.insert(v.end(), 7, "");
  }
  v.push_back(format_number(r->ms, 3));
  return v;
}

namespace {
bool ends_with_nocase(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}
}  // namespace

RowWriter::RowWriter(const std::string& path, std::vector<std::string> columns)
    : columns_(std::move(columns)), path_(path == "-" ? "standard output" : path) {
  if (path == "-") {
    out_ = &std::cout;
    flush_rows_ = true;
  } else {
    jsonl_ = ends_with_nocase(path, ".jsonl");
    std::error_code ec;
    const bool device = std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec);
    if (!jsonl_ && !ends_with_nocase(path, ".csv") && !device)  // /dev/null, a FIFO: CSV
      throw Error(path + ": unknown output format (expected FILE.csv, FILE.jsonl, or - for CSV on stdout)");
    file_.open(path);
    if (!file_) throw Error(path + ": cannot write the output file (" + std::strerror(errno) + ")");
    out_ = &file_;
    flush_rows_ = device;  // a FIFO or a terminal gets each row as it is written
  }
  if (!jsonl_) {
    for (size_t i = 0; i < columns_.size(); ++i) *out_ << (i ? "," : "") << columns_[i];
    *out_ << '\n';
    if (flush_rows_) out_->flush();
    check();
  }
}

RowWriter::~RowWriter() {
  try {
    flush();
  } catch (const Error& e) {  // flush() explicitly to see it
    std::fprintf(stderr, "horizon: %s\n", e.what());
  }
}
void RowWriter::flush() {
  if (!out_) return;
  out_->flush();
  check();
}
void RowWriter::check() {
  if (*out_) return;
  const int err = errno;
  out_ = nullptr;  // nothing more is written, and the destructor does not report it twice
  throw Error(path_ + ": writing the rows failed (" + (err ? std::strerror(err) : "stream error") +
              "); the output is incomplete");
}

namespace {
bool looks_numeric(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}
// RFC 4180: a cell with a comma, a quote, a CR or a newline is quoted, its quotes doubled, its
// newlines kept (read_csv reads them back).
std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}
// The length of the UTF-8 sequence at s[i], or 0 where the bytes are not valid UTF-8.
size_t utf8_length(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  const size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((b(i + k) >> 6) != 0x2) return 0;
  if (n == 2 && c < 0xC2) return 0;  // overlong
  return n;
}
// JSON needs valid UTF-8: a byte that is not part of a UTF-8 sequence (a file name in Latin-1)
// is written as the code point of the same value, \u00XX.
std::string json_escape(const std::string& s) {
  std::string o = "\"";
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (static_cast<unsigned char>(c) >= 0x80) {
      const size_t n = utf8_length(s, i);
      if (n == 0) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned char>(c));
        o += b;
      } else {
        o.append(s, i, n);
        i += n - 1;
      }
      continue;
    }
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else
          o += c;
    }
  }
  return o + "\"";
}
}  // namespace

void RowWriter::write(const std::vector<std::string>& values) {
  if (values.size() != columns_.size()) throw Error("internal: row has the wrong number of values");
  if (!out_) throw Error(path_ + ": an earlier write failed");
  if (jsonl_) {
    *out_ << '{';
    for (size_t i = 0; i < columns_.size(); ++i) {
      const std::string& v = values[i];
      const bool text_col = columns_[i] == "source" || columns_[i] == "file" || columns_[i] == "error" ||
                            columns_[i] == "reason" || columns_[i] == "warning";
      *out_ << (i ? "," : "") << json_escape(columns_[i]) << ':'
            << (v.empty() && !text_col ? "null" : (!text_col && looks_numeric(v) ? v : json_escape(v)));
    }
    *out_ << "}\n";
  } else {
    for (size_t i = 0; i < values.size(); ++i) *out_ << (i ? "," : "") << csv_escape(values[i]);
    *out_ << '\n';
  }
  if (flush_rows_) out_->flush();
  check();
}

}  // namespace horizon
