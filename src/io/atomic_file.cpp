#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <streambuf>
#include <system_error>
#include <vector>

namespace flowarrest {
namespace {

// A write-only stream buffer over a file descriptor that keeps the errno of the first failed
// write: std::ofstream reports only that something failed, and by the time it says so errno may
// have been overwritten, so a full disk would read "error while writing" without its reason.
class FileBuffer : public std::streambuf {
 public:
  explicit FileBuffer(int fd) : fd_(fd), buffer_(1 << 20) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  FileBuffer(const FileBuffer&) = delete;
  FileBuffer& operator=(const FileBuffer&) = delete;
  ~FileBuffer() override {
    if (fd_ >= 0) ::close(fd_);
  }

  // Writes what is buffered, forces it to the disk and closes the file (close reports some
  // errors, e.g. of a network file system, that no write did). Without the fsync a crash of the
  // machine soon after the rename could leave the new name on an empty or partial file on file
  // systems that order metadata before data. Returns false with error() set on failure.
  bool finish() {
    const bool flushed = drain();
    const int fd = fd_;
    fd_ = -1;
    // EINVAL: a file that cannot be synchronised (a pipe, some special files); nothing to do.
    if (flushed && ::fsync(fd) != 0 && errno != EINVAL && error_ == 0) error_ = errno;
    if (::close(fd) != 0 && error_ == 0) error_ = errno;
    return flushed && error_ == 0;
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    // A large block (a whole dump) goes straight to the file, not through the buffer.
    if (n >= static_cast<std::streamsize>(buffer_.size())) {
      if (!drain() || !write_all(s, static_cast<std::size_t>(n))) return 0;
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return write_all(buffer_.data(), n);
  }
  bool write_all(const char* data, std::size_t n) {
    if (error_ != 0) return false;
    while (n > 0) {
      const ssize_t written = ::write(fd_, data, n);
      if (written < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      data += written;
      n -= static_cast<std::size_t>(written);
    }
    return true;
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

[[noreturn]] void fail(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  try {
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) fail(errno, "cannot open '" + temporary + "' for writing");
    FileBuffer buffer(fd);
    {
      std::ostream out(&buffer);
      write(out);
      out.flush();
      // A failure of the stream with no failed write: the writer's own (e.g. a formatting one).
      if (!out && buffer.error() == 0) fail(EIO, "error while writing '" + temporary + "'");
    }
    if (!buffer.finish()) fail(buffer.error(), "error while writing '" + temporary + "'");
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) throw std::system_error(ec, "cannot rename '" + temporary + "' to '" + path + "'");
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

}  // namespace flowarrest
