// `flowarrest plot DIR`: the figures of a run (python/plot_run.py, run with Debian's python3,
// which has numpy and matplotlib): fig2_bulk.png (gamma_dot with the threshold and t_c, phi, z,
// mu against log t, as the paper's Fig. 2), fig34_fabric.png (a_c*, a_n*, a_t* and their sum
// against t, Figs. 3-4) and force_network.png (the contact forces of a snapshot, Fig. 1b-c).
//
// The script is looked for at $FLOWARREST_PLOT_SCRIPT, beside an installed program
// (<prefix>/share/flowarrest/python/plot_run.py) and in the source tree the program was built
// from; the interpreter is $FLOWARREST_PYTHON, else /usr/bin/python3.
#pragma once

#include <CLI/CLI.hpp>

namespace flowarrest::app {

void add_plot_command(CLI::App& app);

}  // namespace flowarrest::app
