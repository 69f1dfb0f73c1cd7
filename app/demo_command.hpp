// `flowarrest demo`: the default job until `flowarrest run` exists. Compacts a random gas into a
// dense frictional packing, runs it in the fixed cell and prints what it measured.
#pragma once

#include <CLI/CLI.hpp>

namespace flowarrest::app {

void add_demo_command(CLI::App& app);

}  // namespace flowarrest::app
