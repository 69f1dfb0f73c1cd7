// flowarrest: stress-controlled DEM of frictional spheres. The program is a thin front end over
// the engine library; each subcommand lives in its own file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "core/errors.hpp"
#include "demo_command.hpp"
#include "ensemble_command.hpp"
#include "plot_command.hpp"
#include "run/summary.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"flowarrest: stress-controlled simulations of frictional granular flow and arrest"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       fmt::format("flowarrest {} ({})", flowarrest::flowarrest_version(),
                                   flowarrest::flowarrest_build()));
  flowarrest::app::add_run_commands(app);
  flowarrest::app::add_ensemble_commands(app);
  flowarrest::app::add_plot_command(app);
  flowarrest::app::add_demo_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const flowarrest::InputError& e) {
    fmt::print(stderr, "flowarrest: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flowarrest: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
