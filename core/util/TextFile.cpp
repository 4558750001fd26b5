#include "core/util/TextFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/util/Errors.hpp"

namespace riser {

namespace {

const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string limitText(std::size_t max_bytes) {
  if (max_bytes % (std::size_t{1} << 20) == 0) return std::to_string(max_bytes >> 20) + " MiB";
  return std::to_string(max_bytes) + " bytes";
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readTextFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  std::string expected = "expected a regular file (" + what + ") of at most " + limitText(max_bytes);
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer (forever).
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)};
  if (f.fd < 0) {
    int e = errno;
    throw SceneError(path + ": cannot open file (" + what + "): " + std::strerror(e));
  }
  struct stat sb {};
  if (::fstat(f.fd, &sb) != 0) {
    int e = errno;
    throw SceneError(path + ": cannot stat file (" + what + "): " + std::strerror(e));
  }
  if (!S_ISREG(sb.st_mode)) throw SceneError(path + ": " + expected + ", got " + kindOf(sb.st_mode));
  if (sb.st_size < 0 || static_cast<unsigned long long>(sb.st_size) > max_bytes)
    throw SceneError(path + ": " + expected + ", got " + std::to_string(static_cast<long long>(sb.st_size)) + " bytes");
  // Read at most max_bytes + 1 whatever fstat said (the file may grow, and files in /proc or
  // /sys report sizes that are not their contents).
  std::string text;
  text.reserve(static_cast<std::size_t>(sb.st_size));
  char buf[65536];
  for (;;) {
    std::size_t want = std::min(sizeof buf, max_bytes + 1 - text.size());
    ssize_t n = ::read(f.fd, buf, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      throw SceneError(path + ": cannot read file (" + what + "): " + std::strerror(e));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > max_bytes) throw SceneError(path + ": " + expected + ", got more than that (the file grew while it was read)");
  }
  return text;
}

}  // namespace riser
