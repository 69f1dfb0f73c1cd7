#include "run/run_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/atomic_file.hpp"
#include "run/summary.hpp"

namespace flowarrest {
namespace fs = std::filesystem;

namespace {

constexpr const char* snapshots_folder = "snapshots";

// What the run writes at the top of its directory (docs/run.md "The output directory"); the
// figures are `flowarrest plot`'s and error.txt an ensemble's (a failed run's error), of the same
// run, and would describe the old one after a replacement.
constexpr std::string_view top_level_files[] = {
    run_marker_name, "config.toml",      "timeseries.csv",   "checkpoint.bin",
    "final.data",    "summary.json",     "performance.json", "error.txt",
    "fig2_bulk.png", "fig34_fabric.png", "force_network.png"};

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// particles.STEP.dump and contacts.STEP.dump (run/run_directory.cpp names them).
bool is_snapshot(std::string_view name) {
  for (std::string_view kind : {std::string_view("particles."), std::string_view("contacts.")}) {
    if (starts_with(name, kind) && name.size() > kind.size() + 5 &&
        name.substr(name.size() - 5) == ".dump" &&
        all_digits(name.substr(kind.size(), name.size() - kind.size() - 5))) {
      return true;
    }
  }
  return false;
}

bool is_final_run_file(std::string_view name, bool in_snapshots) {
  if (in_snapshots) return is_snapshot(name);
  for (std::string_view f : top_level_files) {
    if (name == f) return true;
  }
  return false;
}

// The writer is alive if a signal could be sent to it. This process counts as dead: it is not
// writing while it sets up its directory, and a container restarted with the same process id
// would otherwise never clean up the files of its predecessor.
bool process_alive(long pid) {
  if (pid <= 0 || pid == static_cast<long>(::getpid())) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

std::vector<fs::path> entries_of(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    out.push_back(it->path());
  }
  return out;
}

void remove_or_throw(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
  if (ec) throw std::system_error(ec, "cannot remove '" + p.string() + "'");
}

// Files only: a folder that happens to carry a run file's name is not the program's.
bool is_file_or_link(const fs::path& p) {
  std::error_code ec;
  const fs::file_status s = fs::symlink_status(p, ec);
  return !ec && (fs::is_regular_file(s) || fs::is_symlink(s));
}

}  // namespace

bool is_run_temporary(const std::string& name, bool in_snapshots, long* pid) {
  const std::string_view n = name;
  const auto at = n.rfind(".tmp.");
  if (at == std::string_view::npos || at == 0) return false;
  const std::string_view digits = n.substr(at + 5);
  if (!all_digits(digits) || digits.size() > 9) return false;
  if (!is_final_run_file(n.substr(0, at), in_snapshots)) return false;
  if (pid) *pid = std::stol(std::string(digits));
  return true;
}

bool is_run_file(const std::string& name, bool in_snapshots) {
  return is_final_run_file(name, in_snapshots) || is_run_temporary(name, in_snapshots);
}

bool has_run_marker(const std::string& dir) {
  return is_file_or_link(fs::path(dir) / run_marker_name);
}

void write_run_marker(const std::string& dir) {
  write_file_atomically((fs::path(dir) / run_marker_name).string(), [](std::ostream& out) {
    out << "flowarrest " << flowarrest_version()
        << "\nThis directory is a flowarrest run: `flowarrest run --force` replaces only the files "
           "flowarrest wrote here.\n";
  });
}

void remove_run_files(const std::string& dir) {
  for (const fs::path& p : entries_of(dir)) {
    if (is_file_or_link(p) && is_run_file(p.filename().string(), false)) remove_or_throw(p);
  }
  const fs::path snapshots = fs::path(dir) / snapshots_folder;
  std::error_code ec;
  if (!fs::is_directory(snapshots, ec)) return;
  for (const fs::path& p : entries_of(snapshots)) {
    if (is_file_or_link(p) && is_run_file(p.filename().string(), true)) remove_or_throw(p);
  }
  // The folder goes only if the run's files were all it held (and it is not a link to one
  // elsewhere, which the researcher set up).
  if (!fs::is_symlink(fs::symlink_status(snapshots, ec)) && fs::is_empty(snapshots, ec)) {
    remove_or_throw(snapshots);
  }
}

int remove_stale_temporaries(const std::string& dir) {
  int removed = 0;
  for (const bool in_snapshots : {false, true}) {
    const fs::path folder = in_snapshots ? fs::path(dir) / snapshots_folder : fs::path(dir);
    for (const fs::path& p : entries_of(folder)) {
      long pid = 0;
      if (!is_file_or_link(p) || !is_run_temporary(p.filename().string(), in_snapshots, &pid)) {
        continue;
      }
      if (process_alive(pid)) continue;
      std::error_code ec;
      if (fs::remove(p, ec)) ++removed;
    }
  }
  return removed;
}

}  // namespace flowarrest
