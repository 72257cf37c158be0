#include "tools/dataset/dataset.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/scratch.h"
#include "sensors/common/error.h"
#include "sensors/common/rng.h"

namespace gvo::tools {
namespace {

namespace fs = std::filesystem;

constexpr char kHeader[] = "gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw\n";

// A scratch folder per test, removed afterwards.
class DatasetTest : public gvo::testing::ScratchDirTest {
 protected:
  // Expects ReadTruthCsv on `text` to throw an InputError holding every one of `parts`
  // ("FILE:LINE:" is passed as ":LINE:" and completed here).
  void ExpectReadError(const std::string& text, int line, std::initializer_list<std::string> parts) {
    SCOPED_TRACE(text);
    const std::string path = Write("bad.csv", text);
    try {
      ReadTruthCsv(path);
      ADD_FAILURE() << "no InputError thrown";
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string where = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
      EXPECT_EQ(what.rfind(where, 0), 0u) << "expected '" << where << "' at the start of: " << what;
      for (const auto& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
  // Names in the scratch folder.
  std::set<std::string> Listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }
};

std::string Row(const std::string& week, const std::string& tow, const std::string& q = "0,0,0,1") {
  return week + "," + tow + ",6378137.0,0.0,0.0," + q + "\n";
}

TEST_F(DatasetTest, TruthCsvRoundTripsToThePrintedPrecision) {
  Rng rng(11);
  std::vector<TruthSample> in;
  gnss::GpsTime t(2134, 604790.0);  // crosses a week boundary
  for (int k = 0; k < 200; ++k) {
    TruthSample s;
    s.t = t + 0.25 * k + rng.Uniform(0.0, 0.01);
    s.r_ve_ine = Eigen::Vector3d(rng.Uniform(-6.4e6, 6.4e6), rng.Uniform(-6.4e6, 6.4e6), rng.Uniform(-6.4e6, 6.4e6));
    Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
    s.q_ev = q.normalized();
    in.push_back(s);
  }
  const std::string text = FormatTruthCsv(in);
  EXPECT_EQ(text.rfind(kHeader, 0), 0u);
  const auto out = ReadTruthCsv(Write("truth.csv", text));
  ASSERT_EQ(out.size(), in.size());
  for (size_t k = 0; k < in.size(); ++k) {
    EXPECT_LE(std::fabs(out[k].t - in[k].t), 0.5e-4 + 1e-9) << k;  // %.4f
    EXPECT_LE((out[k].r_ve_ine - in[k].r_ve_ine).cwiseAbs().maxCoeff(), 0.5e-4 + 1e-9) << k;
    EXPECT_LE(out[k].q_ev.angularDistance(in[k].q_ev), 1e-8) << k;  // %.9f, either sign of q
    EXPECT_GE(out[k].q_ev.w(), 0.0) << k;                           // written with qw >= 0
  }
  EXPECT_EQ(out.front().t.week(), 2134);
  EXPECT_EQ(out.back().t.week(), 2135);
}

TEST_F(DatasetTest, TowThatRoundsUpToAWholeWeekCarriesIntoTheWeek) {
  TruthSample s;
  s.t = gnss::GpsTime(2134, 604799.99996);
  s.r_ve_ine = Eigen::Vector3d(1, 2, 3);
  const std::string text = FormatTruthCsv({s});
  EXPECT_NE(text.find("\n2135,0.0000,"), std::string::npos) << text;
  const auto out = ReadTruthCsv(Write("truth.csv", text));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_LE(std::fabs(out[0].t - s.t), 0.5e-4);
}

TEST_F(DatasetTest, AcceptsCrlfAndBlankLines) {
  const std::string text = std::string("gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw\r\n") + "2134,1.0,1,2,3,0,0,0,1\r\n\r\n" +
                           "2134,2.0,1,2,3,0,0,0.7071067812,0.7071067812\r\n";
  const auto out = ReadTruthCsv(Write("truth.csv", text));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].t, gnss::GpsTime(2134, 2.0));
  EXPECT_EQ(out[0].r_ve_ine, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(out[1].q_ev.z(), std::sqrt(0.5), 1e-9);
}

TEST_F(DatasetTest, HeaderIsChecked) {
  ExpectReadError("week,tow,x,y,z,qx,qy,qz,qw\n" + Row("2134", "1.0"), 1, {"expected the header 'gps_week,tow_s,x_m,y_m,z_m,qx,qy,qz,qw'"});
  ExpectReadError(Row("2134", "1.0"), 1, {"expected the header"});
  ExpectReadError("", 0, {"no truth samples"});
  ExpectReadError(kHeader, 0, {"no truth samples"});
  const std::string missing = (dir_ / "none.csv").string();
  try {
    ReadTruthCsv(missing);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

TEST_F(DatasetTest, MalformedRowsGiveTheirLine) {
  const std::string h = std::string(kHeader) + Row("2134", "1.0");
  const char* kExpected = "expected 9 comma-separated numbers";
  ExpectReadError(h + "2134,2.0,1,2,3,0,0,0\n", 3, {kExpected});                  // 8 fields
  ExpectReadError(h + "2134,2.0,1,2,3,0,0,0,1,5\n", 3, {kExpected});              // 10 fields
  ExpectReadError(h + "2134,2.0,1,2,3,0,0,0,1x\n", 3, {kExpected});               // trailing text
  ExpectReadError(h + "2134,2.0,1,,3,0,0,0,1\n", 3, {kExpected});                 // empty field
  ExpectReadError(h + "2134,two,1,2,3,0,0,0,1\n", 3, {kExpected});
  ExpectReadError(h + "2134.5,2.0,1,2,3,0,0,0,1\n", 3, {kExpected});              // fractional week
  ExpectReadError(h + "-1,2.0,1,2,3,0,0,0,1\n", 3, {kExpected});
  ExpectReadError(h + "4294969430,2.0,1,2,3,0,0,0,1\n", 3, {kExpected});          // 2^32 + 2134
  ExpectReadError(h + "2134,nan,1,2,3,0,0,0,1\n", 3, {kExpected});
  ExpectReadError(h + "2134,2.0,inf,2,3,0,0,0,1\n", 3, {kExpected});
  ExpectReadError(h + "2134,2.0,1,2,1e999,0,0,0,1\n", 3, {kExpected});
  ExpectReadError(h + "2134,2.0,1,2,3,0,0,nan,1\n", 3, {kExpected});
  ExpectReadError(h + "\n\n" + "2134,2.0;1,2,3,0,0,0,1\n", 5, {kExpected});       // blank lines still count
  ExpectReadError(h + Row("10001", "2.0"), 3, {"gps_week must be in [0, 10000]"});
  ExpectReadError(h + Row("2134", "604800.0"), 3, {"tow_s in [0, 604800)"});
  ExpectReadError(h + Row("2134", "-0.5"), 3, {"tow_s in [0, 604800)"});
  ExpectReadError(h + "2134,2.0,1e9,2,3,0,0,0,1\n", 3, {"within +-1e8 m"});
}

TEST_F(DatasetTest, TimesMustIncrease) {
  const std::string h = std::string(kHeader) + Row("2134", "10.0");
  ExpectReadError(h + Row("2134", "10.0"), 3, {"times must increase"});
  ExpectReadError(h + Row("2134", "9.75"), 3, {"times must increase"});
  ExpectReadError(h + Row("2133", "604799.0"), 3, {"times must increase"});
  const auto ok = ReadTruthCsv(Write("ok.csv", h + Row("2134", "10.25") + Row("2135", "0.0")));
  EXPECT_EQ(ok.size(), 3u);
}

TEST_F(DatasetTest, QuaternionsMustBeOfUnitLength) {
  const std::string h = std::string(kHeader) + Row("2134", "1.0");
  ExpectReadError(h + Row("2134", "2.0", "0,0,0,1.01"), 3, {"quaternion is not of unit length"});
  ExpectReadError(h + Row("2134", "2.0", "0,0,0,0"), 3, {"quaternion is not of unit length"});
  ExpectReadError(h + Row("2134", "2.0", "1,1,1,1"), 3, {"quaternion is not of unit length"});
  // within 1e-3 it is accepted and normalised
  const auto ok = ReadTruthCsv(Write("ok.csv", h + Row("2134", "2.0", "0,0,0,1.0005")));
  EXPECT_NEAR(ok[1].q_ev.norm(), 1.0, 1e-15);
}

TEST_F(DatasetTest, CommitCreatesTheFolderWhole) {
  const std::string target = (dir_ / "out" / "run1").string();  // the parent does not exist yet
  {
    DatasetStaging stage(target);
    std::ofstream(stage.PathOf("gnss/obs.rnx")) << "obs";
    std::ofstream(stage.PathOf("truth.csv")) << "truth";
    EXPECT_FALSE(fs::exists(target)) << "nothing appears before Commit";
    stage.Commit();
    EXPECT_THROW(stage.Commit(), std::logic_error);
  }
  EXPECT_TRUE(fs::is_regular_file(fs::path(target) / "gnss" / "obs.rnx"));
  EXPECT_TRUE(fs::is_regular_file(fs::path(target) / "truth.csv"));
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) names.insert(e.path().filename().string());
  EXPECT_EQ(names, std::set<std::string>{"run1"}) << "no staging folder left beside the dataset";
}

TEST_F(DatasetTest, CommitReplacesAnEarlierDataset) {
  const fs::path target = dir_ / "run";
  fs::create_directories(target / "gnss");
  std::ofstream(target / "meta.yaml") << "old";
  std::ofstream(target / "stale.txt") << "old";
  {
    DatasetStaging stage(target.string());
    std::ofstream(stage.PathOf("meta.yaml")) << "new";
    stage.Commit();
  }
  EXPECT_FALSE(fs::exists(target / "stale.txt"));
  EXPECT_FALSE(fs::exists(target / "gnss"));
  std::ifstream in(target / "meta.yaml");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "new");
  EXPECT_EQ(Listing(), std::set<std::string>{"run"});
}

TEST_F(DatasetTest, WithoutCommitNothingIsLeftBehind) {
  const fs::path target = dir_ / "run";
  {
    DatasetStaging stage(target.string());
    std::ofstream(stage.PathOf("gnss/obs.rnx")) << "partial";
    EXPECT_EQ(Listing().size(), 2u) << "the staging folder and the output's lock exist while staging";
    EXPECT_EQ(Listing().count(".run.lock"), 1u);
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(Listing().empty()) << "no partial folder left";
  // an exception while staging keeps the previous dataset untouched
  fs::create_directories(target);
  std::ofstream(target / "truth.csv") << "previous";
  try {
    DatasetStaging stage(target.string());
    std::ofstream(stage.PathOf("truth.csv")) << "half";
    throw std::runtime_error("emulator failed");
  } catch (const std::runtime_error&) {
  }
  std::ifstream in(target / "truth.csv");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "previous");
  EXPECT_EQ(Listing(), std::set<std::string>{"run"});
}

TEST_F(DatasetTest, ATrailingSlashNamesTheSameFolder) {
  const fs::path target = dir_ / "run";
  {
    DatasetStaging stage(target.string() + "/");
    std::ofstream(stage.PathOf("truth.csv")) << "x";
    stage.Commit();
  }
  EXPECT_TRUE(fs::is_regular_file(target / "truth.csv"));
  EXPECT_EQ(Listing(), std::set<std::string>{"run"});
  std::set<std::string> inside;
  for (const auto& e : fs::directory_iterator(target)) inside.insert(e.path().filename().string());
  EXPECT_EQ(inside, std::set<std::string>{"truth.csv"});
}

TEST_F(DatasetTest, RefusesToReplaceAFolderThatIsNotADataset) {
  const fs::path target = dir_ / "src";
  fs::create_directories(target);
  std::ofstream(target / "main.cc") << "precious";
  try {
    DatasetStaging stage(target.string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not an earlier output"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(target / "main.cc"));
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(DatasetStaging((dir_ / "file").string()), InputError);
  EXPECT_THROW(DatasetStaging(""), InputError);
  EXPECT_THROW(DatasetStaging((dir_ / ".").string()), InputError);
  EXPECT_THROW(DatasetStaging((dir_ / "sub" / "..").string()), InputError);
  EXPECT_EQ(Listing(), (std::set<std::string>{"src", "file"}));
}

}  // namespace
}  // namespace gvo::tools
