// `flowarrest run CONFIG.toml`, `flowarrest resume DIR` and `flowarrest config`: one run of the
// protocol (run/protocol.hpp) into an output directory (run/run_directory.hpp), its
// continuation from the last checkpoint, and the list of configuration keys.
//
// Exit status: 0 when the run finished (t_max or arrest), 2 for bad input (nothing written),
// 3 when a health check stopped a run gone numerically wrong (summary.json says why),
// 130 / 143 after SIGINT / SIGTERM (a checkpoint was written), 75 after --stop-at-step or
// --wall-limit (a checkpoint was written; `flowarrest resume DIR` continues).
#pragma once

#include <CLI/CLI.hpp>

namespace flowarrest::app {

void add_run_commands(CLI::App& app);

}  // namespace flowarrest::app
