#include "fuzz_util.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace horizon::fuzz {

namespace {
namespace fs = std::filesystem;

fs::path base_folder() {
  if (const char* t = std::getenv("TMPDIR"); t && *t) return t;
  std::error_code ec;
  return fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::path("/tmp");
}

// The folder of this process, made once and removed at exit.
struct Folder {
  fs::path path = base_folder() / ("horizon-fuzz-" + std::to_string(::getpid()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string write_input(const std::string& name, const uint8_t* data, size_t size) {
  static Folder folder;
  const fs::path p = folder.path / name;
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  f.close();
  if (!f) contract_broken(("cannot write the fuzz input " + p.string()).c_str(), __FILE__, __LINE__);
  return p.string();
}

}  // namespace horizon::fuzz
