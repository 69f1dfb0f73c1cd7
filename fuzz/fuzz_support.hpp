// Shared by the libFuzzer targets (docs/fuzzing.md): files for the readers that take a path (in
// memory, or in a private scratch folder), and the rule that decides what is a finding.
//
// A reader may refuse its input only with the project's typed error, InputError (core/errors.hpp),
// which names the field and the value. Any other exception is a finding: the target prints it and
// aborts, so that libFuzzer saves the input as a crash. Crashes, sanitizer reports, timeouts
// (-timeout) and allocations beyond -rss_limit_mb / -malloc_limit_mb are findings by libFuzzer's
// own rules.
#pragma once

#include <cxxabi.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>

#include "core/errors.hpp"

namespace flowarrest::fuzz {

// A folder of this process alone (mkdtemp under $TMPDIR, else /tmp), removed at a normal exit.
// libFuzzer's workers (-jobs, -fork) are separate processes and get folders of their own.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/flowarrest-fuzz-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      std::perror("flowarrest fuzz: mkdtemp");
      std::abort();
    }
    static std::string removed_at_exit;
    removed_at_exit = pattern;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(removed_at_exit, ec);
    });
    return pattern;
  }();
  return dir;
}

// Writes the bytes to scratch_dir()/name, replacing what was there, and returns the path (for
// files written once, such as the sweep's base config). A failure to write is the harness's
// problem, not the reader's: it aborts with a message.
inline std::string write_scratch(const std::string& name, const std::uint8_t* data,
                                 std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    std::perror(("flowarrest fuzz: open " + path).c_str());
    std::abort();
  }
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) {
      std::perror(("flowarrest fuzz: write " + path).c_str());
      std::abort();
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return path;
}

// A file in memory (memfd) for the readers that take a path: set() replaces its bytes and returns
// a path that opens it (/proc/self/fd/N). A file on disk rewritten for every input costs ~4 ms on
// ext4 (replacing a file's contents by truncation flushes it at close); this costs microseconds.
class MemoryFile {
 public:
  explicit MemoryFile(const char* name) : fd_(::memfd_create(name, MFD_CLOEXEC)) {
    if (fd_ < 0) {
      std::perror("flowarrest fuzz: memfd_create");
      std::abort();
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  const std::string& set(const void* data, std::size_t size) {
    if (::ftruncate(fd_, 0) != 0) fail("ftruncate");
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(fd_, static_cast<const char*>(data) + done, size - done,
                                 static_cast<off_t>(done));
      if (n <= 0) fail("pwrite");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  [[noreturn]] static void fail(const char* what) {
    std::perror((std::string("flowarrest fuzz: ") + what).c_str());
    std::abort();
  }
  int fd_;
  std::string path_;
};

inline std::string write_scratch(const std::string& name, std::string_view text) {
  return write_scratch(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

// The readable name of an exception's dynamic type.
inline std::string type_name(const std::type_info& type) {
  int status = 0;
  char* name = abi::__cxa_demangle(type.name(), nullptr, nullptr, &status);
  std::string out = status == 0 && name ? name : type.name();
  std::free(name);
  return out;
}

// A finding that is no crash by itself (an undocumented exception, a broken invariant): printed
// on stderr, then abort(), which libFuzzer reports as a deadly signal and saves the input for.
[[noreturn]] inline void finding(const char* target, const std::string& what) {
  std::fprintf(stderr, "\n==flowarrest-fuzz== FINDING in %s: %s\n", target, what.c_str());
  std::fflush(stderr);
  std::abort();
}

// FLOWARREST_FUZZ_VERBOSE set: every input's outcome is printed (accepted, or the InputError), to
// see how far a seed or a saved input gets. Off while fuzzing (it would slow every execution).
inline bool verbose() {
  static const bool on = std::getenv("FLOWARREST_FUZZ_VERBOSE") != nullptr;
  return on;
}

// Runs f: an InputError is the reader refusing bad input as documented; any other exception is a
// finding, reported with its dynamic type.
template <class F>
void expect_input_errors_only(const char* target, F&& f) {
  try {
    f();
    if (verbose()) std::fprintf(stderr, "==flowarrest-fuzz== %s: accepted\n", target);
  } catch (const InputError& e) {
    // The documented refusal.
    if (verbose()) std::fprintf(stderr, "==flowarrest-fuzz== %s: refused: %s\n", target, e.what());
  } catch (const std::exception& e) {
    finding(target,
            std::string("undocumented exception ") + type_name(typeid(e)) + ": " + e.what());
  } catch (...) {
    finding(target, "an exception that is not a std::exception");
  }
}

}  // namespace flowarrest::fuzz
