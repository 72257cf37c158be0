// gvo image-compare: the rows of two image-stats documents, the refusal of other documents,
// and the command's exit statuses with no partial output.
#include "tools/image_quality/image_compare.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "sensors/common/error.h"
#include "tests/testing/run_gvo.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

nlohmann::json Stats(double noise, double survival_10) {
  return {{"tool", "gvo image-stats"},
          {"photometry", {{"noise_sigma", {{"median", noise}}}, {"vignetting", {1.0, 0.9, 0.8}}}},
          {"tracking", {{"survival", {{"10", {{"share", survival_10}, {"tracks", 100}}}}}}}};
}

TEST(ImageCompare, RowsAndVerdicts) {
  const ImageCompare c = CompareImageStats(Stats(2.0, 0.25), {Stats(1.0, 0.3), Stats(1.4, 0.3)}, 0.3, "real",
                                           {"a", "b"});
  ASSERT_EQ(c.rows.size(), 3u);  // only what the documents have
  EXPECT_EQ(c.rows[0].name, "noise sigma (Immerkaer)");
  EXPECT_DOUBLE_EQ(c.rows[0].sim_mean, 1.2);
  EXPECT_FALSE(c.rows[0].within);  // -40 %
  EXPECT_EQ(c.rows[1].name, "outer ring over the centre's");
  EXPECT_TRUE(c.rows[1].within);
  EXPECT_EQ(c.rows[2].name, "tracks alive after 10 frames");
  EXPECT_DOUBLE_EQ(c.rows[2].real, 25.0);  // in %
  EXPECT_TRUE(c.rows[2].within);           // +20 %
  EXPECT_EQ(c.compared, 3u);
  EXPECT_EQ(c.within, 2u);
}

TEST(ImageCompare, RefusesOtherDocuments) {
  nlohmann::json gnss = {{"tool", "gvo gnss-stats"}};
  try {
    CompareImageStats(Stats(1, 1), {gnss}, 0.3, "real", {"sim.json"});
    FAIL() << "accepted a gnss-stats document";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CompareImageStats(Stats(1, 1), {}, 0.3, "real", {}), InputError);
  EXPECT_THROW(CompareImageStats(Stats(1, 1), {Stats(1, 1)}, 0.0, "real", {}), InputError);
}

class ImageCompareCommand : public testing::ScratchDirTest {};

TEST_F(ImageCompareCommand, WritesTheTableOrExitsTwo) {
  const std::string real = Write("real/stats.json", Stats(2.0, 0.25).dump());
  const std::string sim = Write("sim/stats.json", Stats(1.9, 0.26).dump());
  const std::string out = Path("out");
  auto r = testing::RunGvo("image-compare --real " + Path("real") + " --sim " + sim + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(testing::Slurp(out + "/compare.md").find("**3 of 3 statistics within +-30 %.**"), std::string::npos);
  const std::string bad = Write("bad.json", "{not json");
  const std::string out2 = Path("out2");
  r = testing::RunGvo("image-compare --real " + bad + " --sim " + sim + " --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  r = testing::RunGvo("image-compare --real " + real + " --sim " + sim + " --tolerance 0 --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--tolerance"), std::string::npos) << r.output;
  r = testing::RunGvo("image-compare --real " + real + " --out " + out2);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out2));
}

}  // namespace
}  // namespace gvo::tools
