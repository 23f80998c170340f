#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace uavarena {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

void write_all(int fd, const char* data, size_t size, const std::string& path) {
  while (size > 0) {
    ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      throw FileError(path + ": write failed: " + errno_text());
    }
    data += written;
    size -= static_cast<size_t>(written);
  }
}

// Makes a rename or a new directory entry durable. Best effort: some file systems refuse to
// fsync a directory (EINVAL), which loses nothing that the rename itself did not promise.
void sync_parent_dir(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& contents) {
  write_file_atomic(path, std::vector<std::string_view>{contents});
}

void write_file_atomic(const std::string& path, const std::vector<std::string_view>& parts) {
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path + ": cannot create temporary file: " + errno_text());
  try {
    for (std::string_view part : parts) write_all(fd, part.data(), part.size(), path);
    if (::fsync(fd) != 0) throw FileError(path + ": fsync failed: " + errno_text());
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw FileError(path + ": close failed: " + errno_text());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    throw FileError(path + ": rename failed: " + why);
  }
  sync_parent_dir(path);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw FileError(path + ": read failed");
  return buffer.str();
}

void append_line_durable(const std::string& path, const std::string& line) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path + ": cannot open for appending: " + errno_text());
  struct stat before {};
  if (::fstat(fd, &before) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    throw FileError(path + ": cannot stat: " + why);
  }
  std::string record = line + "\n";
  try {
    write_all(fd, record.data(), record.size(), path);
    if (::fdatasync(fd) != 0) throw FileError(path + ": fdatasync failed: " + errno_text());
  } catch (...) {
    // A full disk can take part of the record: cut it off again, so the log keeps whole
    // records only and the next append does not glue onto a fragment.
    if (::ftruncate(fd, before.st_size) == 0) ::fdatasync(fd);
    ::close(fd);
    throw;
  }
  ::close(fd);
  if (before.st_size == 0) sync_parent_dir(path);  // possibly a new file: make its entry durable
}

size_t drop_partial_last_line(const std::string& path) {
  if (!std::filesystem::exists(path)) return 0;
  std::string text = read_file(path);
  size_t keep = text.rfind('\n');
  keep = (keep == std::string::npos) ? 0 : keep + 1;
  if (keep != text.size()) {
    if (::truncate(path.c_str(), static_cast<off_t>(keep)) != 0)
      throw FileError(path + ": cannot truncate partial record: " + errno_text());
  }
  size_t lines = 0;
  for (size_t i = 0; i < keep; ++i) lines += (text[i] == '\n');
  return lines;
}

void ensure_writable_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw FileError(dir + ": cannot create directory: " + ec.message());
  std::string probe = dir + "/.write_probe." + std::to_string(::getpid());
  int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(dir + ": directory is not writable: " + errno_text());
  bool ok = ::write(fd, "x", 1) == 1;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!ok) throw FileError(dir + ": cannot write to directory (disk full?)");
}

void ensure_writable_parent(const std::string& file) {
  std::string dir = std::filesystem::path(file).parent_path().string();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw FileError(file + ": directory '" + dir + "' does not exist");
  ensure_writable_dir(dir);
}

}  // namespace uavarena
