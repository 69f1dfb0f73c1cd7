// The files a run writes into its output directory, and nothing else: what `run --force` may
// remove, how a directory is recognised as a run, and which temporary files are stale. A run
// directory may hold a researcher's own files beside the run's (notes, a thesis, the config it
// was started from): those are never touched.
#pragma once

#include <filesystem>
#include <string>

namespace flowarrest {

// The marker a run directory gets when it is created: `.flowarrest-run`, holding the version of
// the program that made it. Only a directory with the marker counts as a run: a config.toml
// alone may be the researcher's own.
// The path of the file `name` inside the directory `dir`.
inline std::string file_in(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

inline constexpr const char* run_marker_name = ".flowarrest-run";

// Whether `name` (a file name inside the run directory, or inside its snapshots/ folder when
// in_snapshots) is one the program writes there, temporary files of its atomic writes included.
bool is_run_file(const std::string& name, bool in_snapshots);

// Whether `name` is the temporary file of an atomic write (io/atomic_file.hpp: TARGET.tmp.PID)
// of a run file; gives the writer's process id in *pid if so.
bool is_run_temporary(const std::string& name, bool in_snapshots, long* pid = nullptr);

// Whether the directory holds the run marker.
bool has_run_marker(const std::string& dir);

// Writes the marker (atomically). Throws std::system_error naming the path on failure.
void write_run_marker(const std::string& dir);

// Removes the run's files from dir and from dir/snapshots (and snapshots/ itself once it is
// empty), leaving every other file and folder as it was. Throws std::system_error naming the
// path it could not remove.
void remove_run_files(const std::string& dir);

// Removes the temporary files of atomic writes into dir and dir/snapshots that a killed writer
// left behind: those whose process no longer exists (a live one may still rename its file into
// place). Returns how many were removed; failures to remove are ignored (the file is harmless).
int remove_stale_temporaries(const std::string& dir);

}  // namespace flowarrest
