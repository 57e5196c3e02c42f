// What every fuzz target shares: the input as a file (the readers under test take paths, as the
// CLI gives them), and a check that aborts, so that libFuzzer keeps the input that broke a
// contract.
#pragma once

#include <sanitizer/common_interface_defs.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace horizon::fuzz {

// Writes `data` to `name` in this process's own folder (under $TMPDIR, else /dev/shm or /tmp) and
// returns its path. The folder is removed when the process ends.
std::string write_input(const std::string& name, const uint8_t* data, size_t size);

// The input's bytes as text.
inline std::string as_text(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

// Through the sanitizers' report stream, which libFuzzer keeps open under -close_fd_mask.
[[noreturn]] inline void contract_broken(const char* what, const char* file, int line) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s:%d: contract broken: %s", file, line, what);
  __sanitizer_report_error_summary(buf);
  std::abort();
}

}  // namespace horizon::fuzz

// A contract of the code under test; a failure is a finding.
#define FUZZ_CHECK(cond) ((cond) ? void(0) : horizon::fuzz::contract_broken(#cond, __FILE__, __LINE__))
