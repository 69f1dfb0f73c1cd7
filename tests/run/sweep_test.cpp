// Sweep files: expansion into runs (order, names, groups, configs) and bad input named.
#include "run/sweep.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "io/config.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {

struct SweepFixture {
  test::ScratchDir dir{"flowarrest-sweep-test"};
  SweepFixture() { test::write_text(dir / "base.toml", "[system]\nn = 50\nseed = 7\n"); }
  Sweep parse(const std::string& text) {
    return parse_sweep(text, "sweep.toml", dir.path().string());
  }
};

TEST(Sweep, ExpandsEveryCombinationWithSeedsOutermost) {
  SweepFixture f;
  const Sweep s = f.parse(
      "base = \"base.toml\"\n[seeds]\nfirst = 3\ncount = 2\n[set]\n\"run.t_max\" = 10.0\n"
      "[vary]\n\"stress.tau_ratio\" = [0.1, 0.35]\n\"contact.mu_s\" = [1.0, 0.001]\n");
  ASSERT_EQ(s.runs.size(), 8u);
  ASSERT_EQ(s.varied_keys, (std::vector<std::string>{"stress.tau_ratio", "contact.mu_s"}));
  // The keys in the order written (the first varies slowest), all groups of a seed first.
  EXPECT_EQ(s.runs[0].name, "tau_ratio=0.1,mu_s=1/seed=0003");
  EXPECT_EQ(s.runs[1].name, "tau_ratio=0.1,mu_s=0.001/seed=0003");
  EXPECT_EQ(s.runs[2].name, "tau_ratio=0.35,mu_s=1/seed=0003");
  EXPECT_EQ(s.runs[4].name, "tau_ratio=0.1,mu_s=1/seed=0004");
  EXPECT_EQ(s.runs[3].group, "tau_ratio=0.35,mu_s=0.001");
  for (std::size_t k = 0; k < s.runs.size(); ++k) {
    const RunSpec& r = s.runs[k];
    EXPECT_EQ(r.index, k);
    EXPECT_EQ(r.config.system.seed, r.seed);
    EXPECT_EQ(r.config.system.n, 50u);  // from the base
    EXPECT_DOUBLE_EQ(r.config.run.t_max, 10.0);
  }
  EXPECT_DOUBLE_EQ(s.runs[3].config.stress.tau_ratio, 0.35);
  EXPECT_DOUBLE_EQ(s.runs[3].config.contact.mu_s, 0.001);
  EXPECT_EQ(s.runs[3].values[1], (std::pair<std::string, std::string>{"contact.mu_s", "0.001"}));
}

TEST(Sweep, TablesAndDefaultsWork) {
  SweepFixture f;
  // Dotted keys as tables; no [seeds]: the base's seed; no [vary]: one group "base".
  const Sweep s = f.parse("base = \"base.toml\"\n[set.run]\nt_max = 20.0\n");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(s.runs[0].name, "base/seed=0007");
  EXPECT_DOUBLE_EQ(s.runs[0].config.run.t_max, 20.0);
}

TEST(Sweep, BadInputNamesTheKey) {
  SweepFixture f;
  const auto message = [&](const std::string& text) {
    try {
      f.parse(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message("[seeds]\ncount = 2\n").find("base"), std::string::npos);
  EXPECT_NE(message("base = \"missing.toml\"\n").find("missing.toml"), std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\nbases = 1\n").find("unknown sweep key"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"contact.mu\" = [1.0]\n").find("contact.mu"),
            std::string::npos);
  EXPECT_NE(
      message("base = \"base.toml\"\n[vary]\n\"contact.mu_s\" = 1.0\n").find("vary.contact.mu_s"),
      std::string::npos);
  EXPECT_NE(
      message("base = \"base.toml\"\n[vary]\n\"contact.mu_s\" = [-1.0]\n").find("contact.mu_s"),
      std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"system.seed\" = [1, 2]\n").find("[seeds]"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[seeds]\ncount = 0\n").find("seeds.count"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"contact.mu_s\" = [1.0, 1.0]\n")
                .find("share the directory"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"cell.omega_g\" = [0.1]\n"
                    "\"contact.kn\" = [1.0]\n\"contact.omega_g\" = [1.0]\n")
                .find("contact.omega_g"),
            std::string::npos);
}

// Every config and sweep the repository ships (examples/) is valid input: a study script must
// not fail on its own sweep after hours of other runs.
TEST(Examples, EveryShippedConfigAndSweepIsValid) {
  namespace fs = std::filesystem;
  std::size_t sweeps = 0, configs = 0;
  for (const auto& entry : fs::recursive_directory_iterator(FLOWARREST_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    const std::string path = entry.path().string();
    try {
      if (text.str().find("[seeds]") != std::string::npos) {
        EXPECT_FALSE(read_sweep_file(path).runs.empty()) << path;
        ++sweeps;
      } else {
        validate(read_config_file(path));
        ++configs;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
  EXPECT_GE(sweeps, 10u);
  EXPECT_GE(configs, 3u);
}

}  // namespace
}  // namespace flowarrest
