#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "polygmap/core/error.hpp"

namespace polygmap {

void writeFileAtomic(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".partial." + std::to_string(::getpid());
  auto fail = [&](const char* what) {
    const std::string reason = std::string(what) + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    throw InputError(path + ": cannot write (" + reason + ")");
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("open");
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      errno = e;
      fail("write");
    }
    done += static_cast<size_t>(n);
  }
  // The data reaches the storage before the name does: after a crash of the machine the new
  // name never points at a file with missing blocks.
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    fail("fsync");
  }
  if (::close(fd) != 0) fail("close");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename");
}

void prepareOutputFolder(const std::string& dir, const std::vector<std::string>& files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the output folder (" + ec.message() + ")");
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": is not a folder");
  for (const std::string& name : files) {
    const fs::path p = fs::path(dir) / name;
    const fs::file_status st = fs::symlink_status(p, ec);
    if (!fs::exists(st) || fs::is_regular_file(fs::status(p, ec))) continue;
    throw InputError(p.string() + (fs::is_directory(p, ec) ? ": is a folder, not a file" : ": is not a regular file"));
  }
  // A read-only mount or a folder without write permission fails here, not after the work.
  const std::string probe = (fs::path(dir) / (".write-probe." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(dir + ": cannot write into the output folder (" + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace polygmap
