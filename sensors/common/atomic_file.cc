#include "sensors/common/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "sensors/common/error.h"

namespace gvo {

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), tmp_path_(path + ".tmp." + std::to_string(::getpid())) {
  out_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot open " + tmp_path_ + " for writing: " + std::strerror(errno));
  errno = 0;  // what a write into the stream meets (ENOSPC, EFBIG) is told at Commit
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(tmp_path_.c_str());
  }
}

void AtomicFile::Commit() {
  out_.flush();
  // a full disk (ENOSPC) or a file-size limit (EFBIG) shows here or at close
  if (!out_) throw std::runtime_error("write failed: " + tmp_path_ + (errno ? std::string(": ") + std::strerror(errno) : ""));
  out_.close();
  if (out_.fail())
    throw std::runtime_error("write failed at close: " + tmp_path_ + (errno ? std::string(": ") + std::strerror(errno) : ""));
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_path_.c_str());
    throw std::runtime_error("cannot rename " + tmp_path_ + " to " + path_);
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  AtomicFile f(path);
  f.stream() << contents;
  f.Commit();
}

std::string ReadFileOrThrow(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void MakeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error("cannot create directory " + path + ": " + ec.message());
}

}  // namespace gvo
