// Output files are written to a temporary name beside the target and renamed into place, so a
// reader never sees a half-written file and a failed write leaves the old file untouched.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace flowarrest {

// Calls write(stream) on a temporary file (path.tmp.PID) and renames it to path. Throws
// std::system_error (a std::runtime_error) naming the path and the system's reason (e.g. "No
// space left on device") if the file cannot be written; the temporary file is then removed.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

}  // namespace flowarrest
