#include "plot_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "python_script.hpp"

namespace flowarrest::app {
namespace {
namespace fs = std::filesystem;

struct PlotOptions {
  std::string dir;
  std::string snapshot;  // step of the force-network snapshot (default: the last)
  std::string python;
};

void plot(const PlotOptions& o) {
  if (!fs::exists(fs::path(o.dir) / "timeseries.csv")) {
    throw InputError("plot", o.dir, "holds no timeseries.csv (not a run directory?)");
  }
  std::vector<std::string> args = {o.dir};
  if (!o.snapshot.empty()) args.insert(args.end(), {"--snapshot", o.snapshot});
  const int status = run_python_script("plot_run.py", "FLOWARREST_PLOT_SCRIPT", args, o.python);
  if (status != 0) throw CLI::RuntimeError(status);
}

}  // namespace

void add_plot_command(CLI::App& app) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* p = app.add_subcommand(
      "plot",
      "Draw a run's figures (Fig. 2 bulk panels, Figs. 3-4 fabric, force network) as PNG in DIR");
  p->add_option("dir", options->dir, "the run's output directory")->required();
  p->add_option("--snapshot", options->snapshot,
                "step of the snapshot for the force-network picture (default: the last)");
  p->add_option("--python", options->python, "python interpreter (default: /usr/bin/python3)");
  p->callback([options] { plot(*options); });
}

}  // namespace flowarrest::app
