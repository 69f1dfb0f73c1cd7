// The run configuration (io/config.hpp): the paper's defaults, every kind of error naming the key
// and the value, overrides, and the canonical TOML that reads back bit for bit.
#include "io/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "neighbor/neighbor_list.hpp"
#include "run_test_helpers.hpp"

namespace flowarrest {
namespace {

// The InputError of parsing (and validating) text, or a failure if there is none.
InputError error_of(const std::string& toml) {
  try {
    validate(parse_config(toml, "test.toml"));
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << toml;
  return InputError("", "", "");
}

InputError override_error(const std::string& assignment) {
  RunConfig c;
  try {
    apply_override(c, assignment);
    validate(c);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for --set " << assignment;
  return InputError("", "", "");
}

TEST(Config, DefaultsAreThePapersValues) {
  const RunConfig c = parse_config("", "empty");
  EXPECT_EQ(c.contact.kn, 1.0);
  EXPECT_EQ(c.contact.kt, 1.0);
  EXPECT_EQ(c.contact.gamma_n, 0.5);
  EXPECT_EQ(c.contact.gamma_t, 0.25);
  EXPECT_EQ(c.contact.mu_s, 1.0);
  EXPECT_EQ(c.integration.dt, 0.02);
  EXPECT_EQ(c.stress.p_a, 1e-4);
  EXPECT_EQ(c.cell.omega_g, 0.1);
  EXPECT_EQ(c.cell.reference_reset_interval, 1u);
  EXPECT_EQ(c.initial.volume_fraction, 0.05);
  EXPECT_EQ(c.system.diameter_min, 0.95);
  EXPECT_EQ(c.system.diameter_max, 1.05);
  EXPECT_DOUBLE_EQ(c.system.density, 6.0 / 3.14159265358979323846);
  EXPECT_EQ(c.arrest.threshold, 1e-9);
  EXPECT_EQ(c.system.n, 10000u);
  EXPECT_EQ(c.integration.candidate_gap, NeighborList::default_candidate_gap);
  EXPECT_NO_THROW(validate(c));
  // P_a = p_a I - tau_a (e1 e2 + e2 e1), tau_a = tau_ratio p_a.
  const Mat3 p = c.applied_stress();
  EXPECT_EQ(p(0, 0), 1e-4);
  EXPECT_DOUBLE_EQ(p(0, 1), -c.stress.tau_ratio * 1e-4);
  EXPECT_EQ(p(0, 2), 0.0);
}

TEST(Config, ReadsSectionsAndDottedKeys) {
  const RunConfig c = test::config_from(
      "[contact]\nmu_s = 0.001\n[stress]\ntau_ratio = 0.019\n[system]\nn = 500\nseed = 7\n"
      "[run]\nt_max = 100\n");
  EXPECT_EQ(c.contact.mu_s, 0.001);
  EXPECT_EQ(c.stress.tau_ratio, 0.019);
  EXPECT_EQ(c.system.n, 500u);
  EXPECT_EQ(c.run.t_max, 100.0);  // an integer where a float is expected is accepted
  EXPECT_TRUE(c.explicit_keys.count("contact.mu_s"));
  EXPECT_FALSE(c.explicit_keys.count("contact.kn"));
  const RunConfig d = test::config_from("contact.mu_s = 0.5\n");
  EXPECT_EQ(d.contact.mu_s, 0.5);
}

TEST(Config, UnknownKeyNamesKeyValueAndSuggestion) {
  const InputError e = error_of("[contact]\nmu = 0.5\n");
  EXPECT_EQ(e.field(), "contact.mu");
  EXPECT_EQ(e.value(), "0.5");
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("contact.mu_s"), std::string::npos) << e.what();
  const InputError wrong_section = error_of("[contact]\ndt = 0.01\n");
  EXPECT_EQ(wrong_section.field(), "contact.dt");
  EXPECT_NE(std::string(wrong_section.what()).find("integration.dt"), std::string::npos);
}

TEST(Config, UnknownSection) {
  const InputError e = error_of("[contacts]\nmu_s = 0.5\n");
  EXPECT_EQ(e.field(), "contacts.mu_s");
  EXPECT_NE(std::string(e.what()).find("unknown section [contacts]"), std::string::npos)
      << e.what();
}

TEST(Config, KeyOutsideASection) {
  const InputError e = error_of("mu_s = 0.5\n");
  EXPECT_EQ(e.field(), "mu_s");
  EXPECT_NE(std::string(e.what()).find("contact.mu_s"), std::string::npos) << e.what();
}

TEST(Config, WrongTypes) {
  InputError e = error_of("[contact]\nmu_s = \"high\"\n");
  EXPECT_EQ(e.field(), "contact.mu_s");
  EXPECT_EQ(e.value(), "high");
  EXPECT_NE(std::string(e.what()).find("must be a number"), std::string::npos);
  e = error_of("[system]\nn = 100.5\n");
  EXPECT_EQ(e.field(), "system.n");
  EXPECT_NE(std::string(e.what()).find("must be an integer"), std::string::npos);
  e = error_of("[run]\nstop_at_arrest = 1\n");
  EXPECT_EQ(e.field(), "run.stop_at_arrest");
  EXPECT_NE(std::string(e.what()).find("true or false"), std::string::npos);
  e = error_of("[stress]\napplied = [1e-4, 1e-4, 1e-4]\n");
  EXPECT_EQ(e.field(), "stress.applied");
  EXPECT_NE(std::string(e.what()).find("6 numbers"), std::string::npos);
}

TEST(Config, ValuesOutOfRange) {
  InputError e = error_of("[contact]\nmu_s = -1\n");
  EXPECT_EQ(e.field(), "contact.mu_s");
  EXPECT_EQ(e.value(), "-1");
  EXPECT_NE(std::string(e.what()).find("must not be negative"), std::string::npos) << e.what();
  // kt = 0 would make the Coulomb limit's spring reset divide by zero.
  e = error_of("[contact]\nkt = 0\n");
  EXPECT_EQ(e.field(), "contact.kt");
  e = error_of("[integration]\ndt = 0\n");
  EXPECT_EQ(e.field(), "integration.dt");
  e = error_of("[system]\nn = 1\n");
  EXPECT_EQ(e.field(), "system.n");
  e = error_of("[stress]\np_a = nan\n");
  EXPECT_EQ(e.field(), "stress.p_a");
  e = error_of("[cell]\nflip_tilt = 0.4\n");
  EXPECT_EQ(e.field(), "cell.flip_tilt");
  e = error_of("[contact]\nmodel = \"hertz\"\n");
  EXPECT_EQ(e.field(), "contact.model");
  e = error_of("[run]\nthreads = 0\n");
  EXPECT_EQ(e.field(), "run.threads");
  e = error_of("[run]\nthreads = 5000\n");
  EXPECT_EQ(e.field(), "run.threads");
  e = error_of("[initial]\nsource = \"lattice\"\n");
  EXPECT_EQ(e.field(), "initial.source");
  EXPECT_NE(std::string(e.what()).find("random_gas, data, checkpoint"), std::string::npos);
}

TEST(Config, NonFiniteNumbersAreRefusedAsSuch) {
  // mu_s = inf was "must not be negative". Every numeric key, in the file and by --set; only
  // cell.flip_tilt takes inf (never flip).
  for (const ConfigKeyInfo& k : config_keys()) {
    if (k.type != "float" && k.type != "integer") continue;
    const std::string section = k.key.substr(0, k.key.find('.'));
    const std::string name = k.key.substr(k.key.find('.') + 1);
    for (const char* value : {"inf", "-inf", "nan"}) {
      if (k.key == "cell.flip_tilt") continue;
      SCOPED_TRACE(k.key + " = " + value);
      const InputError e = error_of("[" + section + "]\n" + name + " = " + value + "\n");
      EXPECT_EQ(e.field(), k.key);
      EXPECT_EQ(e.value(), value);
      EXPECT_NE(std::string(e.what()).find("must be finite"), std::string::npos) << e.what();
      const InputError o = override_error(k.key + "=" + value);
      EXPECT_EQ(o.field(), k.key);
      EXPECT_NE(std::string(o.what()).find("must be finite"), std::string::npos) << o.what();
    }
  }
  EXPECT_EQ(test::config_from("[cell]\nflip_tilt = inf\n").cell.flip_tilt,
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(error_of("[cell]\nflip_tilt = -inf\n").field(), "cell.flip_tilt");
}

TEST(Config, AMissingOrUnreadableConfigFileIsBadInput) {
  test::ScratchDir dir;
  const std::string missing = dir / "no_such.toml";
  try {
    read_config_file(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "config file");
    EXPECT_EQ(e.value(), missing);
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
  // A folder opens on Linux and reads as no text, which would be the defaults.
  try {
    read_config_file(dir.path().string());
    ADD_FAILURE() << "no error for a directory";
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), dir.path().string());
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(Config, CrossChecks) {
  InputError e = error_of("[system]\ndiameter_min = 1.1\n");
  EXPECT_EQ(e.field(), "system.diameter_min");
  e = error_of("[run]\noutput_interval = 0.03\n");
  EXPECT_EQ(e.field(), "run.output_interval");
  EXPECT_NE(std::string(e.what()).find("multiple of integration.dt"), std::string::npos);
  e = error_of("[run]\nt_max = 10.5\noutput_interval = 1\n");
  EXPECT_EQ(e.field(), "run.t_max");
  e = error_of("[stress]\napplied = [1e-4, 1e-4, 1e-4, -1e-5, 0, 0]\ntau_ratio = 0.1\n");
  EXPECT_EQ(e.field(), "stress.tau_ratio");
  e = error_of("[initial]\nsource = \"data\"\n");
  EXPECT_EQ(e.field(), "initial.file");
  e = error_of("[initial]\nsource = \"data\"\nfile = \"/no/such/file.data\"\n");
  EXPECT_EQ(e.field(), "initial.file");
  EXPECT_EQ(e.value(), "/no/such/file.data");
  e = error_of("[cell]\nshear_drag = 200\n");
  EXPECT_EQ(e.field(), "cell.shear_drag");
  e = error_of("[cell]\ncouple_diagonal = true\n[stress]\napplied = [1e-4, 2e-4, 1e-4, 0, 0, 0]\n");
  EXPECT_EQ(e.field(), "cell.couple_diagonal");
  EXPECT_NE(std::string(e.what()).find("xx = yy = zz"), std::string::npos) << e.what();
}

TEST(Config, SyntaxErrorNamesTheLine) {
  try {
    parse_config("[contact]\nmu_s = = 1\n", "bad.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "bad.toml");
    EXPECT_NE(e.value().find("line 2"), std::string::npos) << e.what();
  }
}

TEST(Config, Overrides) {
  RunConfig c;
  apply_override(c, "contact.mu_s=0.25");
  apply_override(c, "initial.source=data");  // an unquoted string
  apply_override(c, "run.stop_at_arrest = false");
  apply_override(c, "stress.applied=[1e-4, 2e-4, 3e-4, -1e-5, 0, 0]");
  EXPECT_EQ(c.contact.mu_s, 0.25);
  EXPECT_EQ(c.initial.source, "data");
  EXPECT_FALSE(c.run.stop_at_arrest);
  ASSERT_TRUE(c.stress.applied);
  EXPECT_EQ((*c.stress.applied)[1], 2e-4);
  EXPECT_EQ(c.applied_stress()(0, 1), -1e-5);
  EXPECT_EQ(override_error("contact.mu=1").field(), "contact.mu");
  EXPECT_EQ(override_error("contact.mu_s=abc").value(), "abc");
  EXPECT_EQ(override_error("mu_s").field(), "--set");
  try {
    apply_override(c, "contact.mu_s=0.1", {"run.t_max"});
    FAIL() << "a key outside the allowed set was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "contact.mu_s");
  }
}

TEST(Config, CanonicalTomlReadsBackBitForBit) {
  RunConfig c;
  c.contact.mu_s = 0.1 + 0.2;  // not a short decimal
  c.stress.tau_ratio = 1.0 / 3.0;
  c.system.n = 1234;
  c.cell.flip_tilt = std::numeric_limits<double>::infinity();
  c.initial.file = "/tmp/some \"quoted\" file";
  const RunConfig d = parse_config(to_toml(c), "canonical");
  EXPECT_EQ(to_toml(d), to_toml(c));
  EXPECT_EQ(d.contact.mu_s, c.contact.mu_s);
  EXPECT_EQ(d.stress.tau_ratio, c.stress.tau_ratio);
  EXPECT_EQ(d.system.density, c.system.density);
  EXPECT_EQ(d.cell.flip_tilt, c.cell.flip_tilt);
  EXPECT_EQ(d.initial.file, c.initial.file);
  EXPECT_EQ(to_json(d), to_json(c));
  // With a full tensor, p_a and tau_ratio are written as comments, and it validates again.
  c.stress.applied = std::array<double, 6>{1e-4, 1e-4, 1e-4, -3e-5, 1e-6, 0.0};
  const RunConfig e = parse_config(to_toml(c), "canonical");
  EXPECT_NO_THROW(validate(e, false));
  EXPECT_EQ(e.applied_stress(), c.applied_stress());
}

TEST(Config, EveryKeyIsDocumented) {
  const std::string doc = test::file_bytes(FLOWARREST_DOCS_DIR "/config.md");
  ASSERT_FALSE(doc.empty()) << "docs/config.md not found";
  for (const ConfigKeyInfo& k : config_keys()) {
    EXPECT_NE(doc.find("`" + k.key + "`"), std::string::npos)
        << k.key << " is not in docs/config.md";
  }
}

}  // namespace
}  // namespace flowarrest
