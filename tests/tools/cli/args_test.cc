// ArgParser: values, flags, repeats, numbers with ranges, positionals, --help and the
// messages of bad arguments, word for word.
#include "tools/cli/args.h"

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "tools/batch/jobs.h"
#include "tools/cli/runner_option.h"

namespace gvo::tools {
namespace {

using Args = std::vector<std::string>;

// The message of the InputError that p.Parse(args) throws ("" if none).
std::string ErrorOf(ArgParser& p, const Args& args) {
  try {
    p.Parse(args);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ArgParser, ReadsValuesFlagsAndRepeatsInOrder) {
  std::string out;
  bool quiet = false, align = false;
  std::vector<std::string> dirs, methods;
  ArgParser p("gvo x", "usage\n");
  p.Value("--out", &out).Flag("--quiet", &quiet).Flag("--align", &align).Repeated("--estimate", &dirs);
  p.List("--methods", &methods);
  ASSERT_TRUE(p.Parse({"--estimate", "a", "--out", "o1", "--quiet", "--estimate", "-b", "--out", "o2",
                       "--methods", "spp,tdcp", "--methods", "vo"}));
  EXPECT_EQ(out, "o2") << "the last value counts";
  EXPECT_TRUE(quiet);
  EXPECT_FALSE(align);
  EXPECT_EQ(dirs, (Args{"a", "-b"})) << "the word after an option is its value, even with a '-'";
  EXPECT_EQ(methods, (Args{"spp", "tdcp", "vo"}));
  EXPECT_TRUE(p.Given("--out"));
  EXPECT_FALSE(p.Given("--align"));
}

TEST(ArgParser, ListKeepsEmptyItemsInsideButNotATrailingComma) {
  std::vector<std::string> v;
  ArgParser p("gvo x", "");
  p.List("--methods", &v);
  ASSERT_TRUE(p.Parse({"--methods", "a,,b,"}));
  EXPECT_EQ(v, (Args{"a", "", "b"}));
}

TEST(ArgParser, HelpPrintsTheUsageAndStopsReading) {
  for (const char* help : {"--help", "-h"}) {
    bool quiet = false;
    ArgParser p("gvo x", "usage: gvo x --quiet\n");
    p.Flag("--quiet", &quiet);
    ::testing::internal::CaptureStdout();
    const bool go_on = p.Parse({help, "--quiet", "--bogus"});
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "usage: gvo x --quiet\n");
    EXPECT_FALSE(go_on) << help;
    EXPECT_FALSE(quiet) << "the words after " << help << " are not read";
  }
  // an error before --help is still an error
  ArgParser p("gvo x", "usage\n");
  EXPECT_EQ(ErrorOf(p, {"--bogus", "--help"}), "--bogus: unknown argument of 'gvo x' (see --help)");
}

TEST(ArgParser, MissingValueAndUnknownArgumentNameTheOptionAndTheCommand) {
  std::string out;
  ArgParser p("gvo estimate", "");
  p.Value("--out", &out);
  EXPECT_EQ(ErrorOf(p, {"--out"}), "--out: expected a value after --out");
  EXPECT_EQ(ErrorOf(p, {"--bogus"}), "--bogus: unknown argument of 'gvo estimate' (see --help)");
  EXPECT_EQ(ErrorOf(p, {"file.yaml"}), "file.yaml: unknown argument of 'gvo estimate' (see --help)")
      << "no positionals declared";
  EXPECT_EQ(ErrorOf(p, {"--out=x"}), "--out=x: unknown argument of 'gvo estimate' (see --help)");
}

TEST(ArgParser, PositionalsOneOrMany) {
  std::string file, out;
  ArgParser one("gvo sweep", "");
  one.Positional(&file, "one sweep file").Value("--out", &out);
  ASSERT_TRUE(one.Parse({"a.yaml", "--out", "o"}));
  EXPECT_EQ(file, "a.yaml");
  EXPECT_EQ(ErrorOf(one, {"a.yaml", "b.yaml"}), "b.yaml: unexpected argument; 'gvo sweep' takes one sweep file");
  EXPECT_EQ(ErrorOf(one, {"-x"}), "-x: unknown option of 'gvo sweep' (see --help)");

  std::vector<std::string> inputs;
  ArgParser many("gvo run", "");
  many.Positionals(&inputs).Value("--out", &out);
  ASSERT_TRUE(many.Parse({"a", "--out", "o", "b", "c"}));
  EXPECT_EQ(inputs, (Args{"a", "b", "c"}));
  EXPECT_EQ(ErrorOf(many, {"a", "--bogus"}), "--bogus: unknown option of 'gvo run' (see --help)");
}

TEST(ArgParser, ValueOnceRefusesASecondOne) {
  std::string truth;
  ArgParser p("gvo evaluate", "");
  p.ValueOnce("--truth", &truth, "one ground truth");
  EXPECT_EQ(ErrorOf(p, {"--truth", "a", "--truth", "b"}), "--truth: given twice; expected one ground truth");
  EXPECT_EQ(truth, "a");
}

TEST(ArgParser, NumbersAreFiniteAndInTheirRange) {
  double spacing = 0.0, mask = 0.0;
  ArgParser p("gvo x", "");
  p.Number("--spacing", &spacing).Number("--mask", &mask, "[0, 80]");
  ASSERT_TRUE(p.Parse({"--spacing", " -2.5 ", "--mask", "80"}));
  EXPECT_EQ(spacing, -2.5);
  EXPECT_EQ(mask, 80.0);
  EXPECT_EQ(ErrorOf(p, {"--spacing", "x"}), "--spacing: expected a number, got 'x'");
  EXPECT_EQ(ErrorOf(p, {"--spacing", "nan"}), "--spacing: expected a number, got 'nan'");
  EXPECT_EQ(ErrorOf(p, {"--spacing", ""}), "--spacing: expected a number, got ''");
  EXPECT_EQ(ErrorOf(p, {"--mask", "80.5"}), "--mask: value 80.5 is out of range [0, 80]");
  EXPECT_EQ(ErrorOf(p, {"--mask"}), "--mask: expected a value after --mask");
  EXPECT_THROW(p.Number("--bad", &mask, "0..1"), std::logic_error) << "a malformed interval fails at declaration";
}

TEST(ArgParser, WholeNumbersAreDigitsInTheirRange) {
  int jobs = -1;
  uint64_t seed = 0;
  ArgParser p("gvo x", "");
  p.WholeNumber("--jobs", &jobs, 0, 4096).Alias("-j", "--jobs");
  p.WholeNumber("--seed", &seed, 0, std::numeric_limits<uint64_t>::max());
  ASSERT_TRUE(p.Parse({"-j", "4096", "--seed", "18446744073709551615"}));
  EXPECT_EQ(jobs, 4096);
  EXPECT_EQ(seed, std::numeric_limits<uint64_t>::max());
  EXPECT_TRUE(p.Given("--jobs")) << "an alias counts as its option";
  EXPECT_EQ(ErrorOf(p, {"-j", "4097"}), "-j: expected a whole number in [0, 4096], got '4097'") << "named as typed";
  EXPECT_EQ(ErrorOf(p, {"--jobs", "-1"}), "--jobs: expected a whole number in [0, 4096], got '-1'");
  EXPECT_EQ(ErrorOf(p, {"--jobs", "2.0"}), "--jobs: expected a whole number in [0, 4096], got '2.0'");
  EXPECT_EQ(ErrorOf(p, {"--seed", "18446744073709551616"}),
            "--seed: expected a whole number >= 0, got '18446744073709551616'");
  EXPECT_EQ(ErrorOf(p, {"--seed", ""}), "--seed: expected a whole number >= 0, got ''");
}

TEST(ArgParser, AnOptionDeclaredTwiceIsAProgrammingError) {
  std::string a;
  ArgParser p("gvo x", "");
  p.Value("--out", &a);
  EXPECT_THROW(p.Value("--out", &a), std::logic_error);
  EXPECT_THROW(p.Value("--help", &a), std::logic_error);
  EXPECT_THROW(p.Alias("-o", "--nothing"), std::logic_error);
}

TEST(RunnerOptions, DeclaredOnAParser) {
  RunnerOptions opt;
  ArgParser p("gvo sweep", "");
  AddRunnerOptions(&p, &opt);
  ASSERT_TRUE(p.Parse({}));
  EXPECT_FALSE(RunnerOptionGiven(p));
  ASSERT_TRUE(p.Parse({"--runner", "slurm", "-j", "3", "--parallel-args", "--sshloginfile  hosts", "--sbatch-arg",
                       "--mem=1G", "--sbatch-arg", "--time=5", "--emit-only", "--gvo", "/bin/gvo"}));
  EXPECT_TRUE(RunnerOptionGiven(p));
  EXPECT_EQ(opt.runner, "slurm");
  EXPECT_EQ(opt.jobs, 3);
  EXPECT_EQ(opt.parallel_args, (Args{"--sshloginfile", "hosts"}));
  EXPECT_EQ(opt.sbatch_args, (Args{"--mem=1G", "--time=5"}));
  EXPECT_TRUE(opt.emit_only);
  EXPECT_EQ(opt.gvo_exe, "/bin/gvo");
  EXPECT_EQ(ErrorOf(p, {"--sbatch-arg", "a\nb"}), "--sbatch-arg: expected one line");
  EXPECT_EQ(ErrorOf(p, {"-j"}), "-j: expected a value after -j");
}

}  // namespace
}  // namespace gvo::tools
