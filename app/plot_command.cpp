#include "plot_command.hpp"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.hpp"

extern char** environ;

namespace flowarrest::app {
namespace {
namespace fs = std::filesystem;

struct PlotOptions {
  std::string dir;
  std::string snapshot;  // step of the force-network snapshot (default: the last)
  std::string python;
};

std::vector<fs::path> script_candidates() {
  std::vector<fs::path> c;
  if (const char* env = std::getenv("FLOWARREST_PLOT_SCRIPT")) c.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    c.push_back(exe.parent_path().parent_path() / "share/flowarrest/python/plot_run.py");
    c.push_back(exe.parent_path() / "python/plot_run.py");
  }
#ifdef FLOWARREST_SOURCE_DIR
  c.push_back(fs::path(FLOWARREST_SOURCE_DIR) / "python/plot_run.py");
#endif
  return c;
}

int run_process(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw InputError("python", args[0], "cannot be started");
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw std::runtime_error("waiting for the plot script failed");
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

void plot(const PlotOptions& o) {
  if (!fs::exists(fs::path(o.dir) / "timeseries.csv")) {
    throw InputError("plot", o.dir, "holds no timeseries.csv (not a run directory?)");
  }
  fs::path script;
  std::string searched;
  for (const fs::path& p : script_candidates()) {
    searched += "\n  " + p.string();
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      script = p;
      break;
    }
  }
  if (script.empty()) {
    throw InputError("plot script", "plot_run.py",
                     "not found; looked at:" + searched +
                         "\n(set FLOWARREST_PLOT_SCRIPT to the path of python/plot_run.py)");
  }
  std::string python = o.python;
  if (python.empty()) {
    const char* env = std::getenv("FLOWARREST_PYTHON");
    python = env ? env : "/usr/bin/python3";
  }
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    throw InputError("python", python,
                     "not found (install Debian's python3-numpy and python3-matplotlib, or set "
                     "FLOWARREST_PYTHON)");
  }
  std::vector<std::string> args = {python, script.string(), o.dir};
  if (!o.snapshot.empty()) args.insert(args.end(), {"--snapshot", o.snapshot});
  const int status = run_process(args);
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
